//! Numbers of a scene file: a literal, or an expression string over the
//! file's `[parameters]` (`"a / 40"`, `"10 * sqrt(2 * g * H)"`), evaluated
//! in `f64` through `evalexpr`.
//!
//! Every integer literal is read as a float before evaluation, so `"1/3"`
//! is 0.333…, not integer division. Functions: `sqrt`, `sin`, `cos`, `tan`,
//! `exp`, `ln`, `abs` (and `evalexpr`'s `math::…` names); constant `pi`.
//! An expression evaluates with the same floating-point operations, in the
//! same order, as the Rust expression it is written like, so a file can
//! reproduce an example's numbers to the bit.

use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;

/// A number of the file: a literal or an expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Num {
    /// A literal.
    Value(f64),
    /// An expression over the parameters.
    Expr(String),
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Num;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an expression string such as \"a / 40\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Num, E> {
                Ok(Num::Value(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num::Value(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Num, E> {
                Ok(Num::Value(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Num, E> {
                Ok(Num::Expr(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

impl From<f64> for Num {
    fn from(v: f64) -> Self {
        Num::Value(v)
    }
}

/// Rewrites integer literals as floats (`2` → `2.0`), leaving identifiers
/// (`a1`, `math::sqrt`) and floats (`1.5`, `2e3`) alone, and maps the
/// short function names to `evalexpr`'s.
fn prepare(expr: &str) -> String {
    let chars: Vec<char> = expr.chars().collect();
    let mut out = String::with_capacity(expr.len() + 8);
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let ident_before = i > 0 && (chars[i - 1].is_alphanumeric() || chars[i - 1] == '_');
        if c.is_ascii_digit() && !ident_before {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            let mut float = chars[start..i].contains(&'.');
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                float = true;
                i += 1;
                if i < chars.len() && (chars[i] == '+' || chars[i] == '-') {
                    i += 1;
                }
                while i < chars.len() && chars[i].is_ascii_digit() {
                    i += 1;
                }
            }
            out.extend(&chars[start..i]);
            if !float {
                out.push_str(".0");
            }
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len()
                && (chars[i].is_alphanumeric() || chars[i] == '_' || chars[i] == ':')
            {
                i += 1;
            }
            let word: String = chars[start..i].iter().collect();
            let mapped = match word.as_str() {
                "sqrt" | "sin" | "cos" | "tan" | "exp" | "ln" | "abs" => format!("math::{word}"),
                _ => word,
            };
            out.push_str(&mapped);
        } else {
            out.push(c);
            i += 1;
        }
    }
    out.replace("math::math::", "math::")
}

/// The evaluated parameters of a file.
#[derive(Debug, Clone, Default)]
pub struct Params {
    values: BTreeMap<String, f64>,
}

impl Params {
    /// Evaluates `[parameters]` in dependency order (any order in the
    /// file); an unknown name or a cycle is an error naming the parameter.
    pub fn evaluate(defs: &BTreeMap<String, Num>) -> Result<Self, String> {
        let mut p = Params::default();
        let mut pending: Vec<(&String, &Num)> = defs.iter().collect();
        while !pending.is_empty() {
            let before = pending.len();
            let mut last_err = String::new();
            pending.retain(|(name, num)| match p.eval(num) {
                Ok(v) => {
                    p.values.insert((*name).clone(), v);
                    false
                }
                Err(e) => {
                    last_err = format!("parameters.{name}: {e}");
                    true
                }
            });
            if pending.len() == before {
                return Err(last_err);
            }
        }
        Ok(p)
    }

    /// Defines `name` (when the file does not) as `value`.
    pub fn define(&mut self, name: &str, value: f64) {
        self.values.entry(name.to_string()).or_insert(value);
    }

    /// The value of a parameter.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values.get(name).copied()
    }

    /// Evaluates a number: finite, or an error saying why.
    pub fn eval(&self, num: &Num) -> Result<f64, String> {
        let v = match num {
            Num::Value(v) => *v,
            Num::Expr(e) => {
                let mut ctx = evalexpr::HashMapContext::<evalexpr::DefaultNumericTypes>::new();
                use evalexpr::ContextWithMutableVariables;
                ctx.set_value("pi".into(), evalexpr::Value::Float(std::f64::consts::PI))
                    .map_err(|e| e.to_string())?;
                for (k, v) in &self.values {
                    ctx.set_value(k.clone(), evalexpr::Value::Float(*v))
                        .map_err(|e| e.to_string())?;
                }
                evalexpr::eval_number_with_context(&prepare(e), &ctx)
                    .map_err(|err| format!("cannot evaluate {e:?}: {err}"))?
            }
        };
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("{num:?} is not a finite number"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expressions_evaluate_in_f64_with_the_rust_operations() {
        let mut defs = BTreeMap::new();
        defs.insert("a".to_string(), Num::Value(0.05715));
        defs.insert("dx".to_string(), Num::Expr("a / 40".into()));
        defs.insert("H".to_string(), Num::Expr("2 * a".into()));
        defs.insert(
            "c0".to_string(),
            Num::Expr("10 * sqrt(2 * 9.81 * H)".into()),
        );
        defs.insert("third".to_string(), Num::Expr("1/3".into()));
        let p = Params::evaluate(&defs).unwrap();
        let a = 0.05715f64;
        assert_eq!(p.get("dx").unwrap().to_bits(), (a / 40.0).to_bits());
        let c0 = 10.0 * (2.0 * 9.81 * (2.0 * a)).sqrt();
        assert_eq!(p.get("c0").unwrap().to_bits(), c0.to_bits());
        assert_eq!(p.get("third").unwrap(), 1.0 / 3.0);
        assert_eq!(
            p.eval(&Num::Expr("2e-3 * pi".into())).unwrap(),
            2e-3 * std::f64::consts::PI
        );
    }

    #[test]
    fn unknown_names_and_cycles_name_the_parameter() {
        let mut defs = BTreeMap::new();
        defs.insert("x".to_string(), Num::Expr("y + 1".into()));
        defs.insert("y".to_string(), Num::Expr("x + 1".into()));
        let e = Params::evaluate(&defs).unwrap_err();
        assert!(e.starts_with("parameters."), "{e}");
        let p = Params::default();
        assert!(p.eval(&Num::Expr("1 / 0".into())).is_err());
        assert!(p.eval(&Num::Expr("foo(".into())).is_err());
    }
}
