//! Command-line options shared by every example.
//!
//! `--dx <m>`, `--t-end <s>`, `--out <dir>` (default `out/<example>`),
//! `--kernel wendland|cubic`, `--quick`, `--threads N`,
//! `--memory-limit 8GB|none|available`, plus options
//! registered by each example (`--column-width 0.1`, `--level-probe 0.1,0.2`,
//! flags such as `--no-vtk`). Unknown options and malformed values are
//! reported with the option's name and value. Parsing goes through `clap`
//! (its builder API, since the options are data: the common ones and each
//! example's own).

use crate::core::MemoryLimit;
use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

/// A command-line error: names the option and the offending value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CliError(pub String);

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CliError {}

/// Kernel chosen on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KernelChoice {
    /// Wendland C2 (default).
    Wendland,
    /// Cubic spline.
    Cubic,
}

/// Parsed options: the common ones as fields, example-specific ones by name.
#[derive(Debug, Clone)]
pub struct ExampleArgs {
    /// Example name (for the default output folder).
    pub name: String,
    /// Particle spacing Δx (m), if given.
    pub dx: Option<f64>,
    /// End time (s), if given.
    pub t_end: Option<f64>,
    /// Output folder.
    pub out: PathBuf,
    /// Kernel.
    pub kernel: KernelChoice,
    /// Coarse and short run (for CI).
    pub quick: bool,
    /// Worker threads.
    pub threads: Option<usize>,
    /// Memory limit of the scene and the solver (default: the memory
    /// available); [`from_env`](Self::from_env) makes it the process-wide
    /// default ([`MemoryLimit::set_as_default`]).
    pub memory_limit: Option<MemoryLimit>,
    values: BTreeMap<String, String>,
    flags: Vec<String>,
}

/// Description of an example-specific option for `--help`.
#[derive(Debug, Clone, Copy)]
pub struct OptSpec {
    /// Name without the leading dashes.
    pub name: &'static str,
    /// Whether it takes a value.
    pub takes_value: bool,
    /// Help text.
    pub help: &'static str,
}

const COMMON: &[OptSpec] = &[
    OptSpec {
        name: "dx",
        takes_value: true,
        help: "particle spacing in m",
    },
    OptSpec {
        name: "t-end",
        takes_value: true,
        help: "simulated time in s",
    },
    OptSpec {
        name: "out",
        takes_value: true,
        help: "output folder (default out/<example>)",
    },
    OptSpec {
        name: "kernel",
        takes_value: true,
        help: "wendland | cubic",
    },
    OptSpec {
        name: "quick",
        takes_value: false,
        help: "coarse and short run (CI)",
    },
    OptSpec {
        name: "threads",
        takes_value: true,
        help: "worker threads",
    },
    OptSpec {
        name: "no-vtk",
        takes_value: false,
        help: "do not write VTK frames",
    },
    OptSpec {
        name: "boundary",
        takes_value: true,
        help: "wall model: dbc | mdbc (no-slip) | mdbc-freeslip",
    },
    OptSpec {
        name: "memory-limit",
        takes_value: true,
        help: "memory the scene may use: a size (8GB, 512MiB), none, or available (default)",
    },
    OptSpec {
        name: "frames",
        takes_value: true,
        help: "number of VTK frames (default 50)",
    },
];

fn parse_f64(name: &str, v: &str) -> Result<f64, CliError> {
    v.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| CliError(format!("--{name}: expected a finite number, got {v:?}")))
}

impl ExampleArgs {
    /// Parses `std::env::args()` for example `name` with its own `extra`
    /// options, and makes `--memory-limit` the process-wide default.
    pub fn from_env(name: &str, extra: &[OptSpec]) -> Result<Self, CliError> {
        let args = Self::parse(name, extra, std::env::args().skip(1))?;
        if let Some(limit) = args.memory_limit {
            limit.set_as_default();
        }
        Ok(args)
    }

    /// Parses an argument list (without the program name).
    pub fn parse(
        name: &str,
        extra: &[OptSpec],
        args: impl IntoIterator<Item = String>,
    ) -> Result<Self, CliError> {
        let mut out = Self {
            name: name.to_string(),
            dx: None,
            t_end: None,
            out: PathBuf::from("out").join(name),
            kernel: KernelChoice::Wendland,
            quick: false,
            threads: None,
            memory_limit: None,
            values: BTreeMap::new(),
            flags: Vec::new(),
        };
        // Parsing is clap's (builder API: the options are data, the
        // common ones plus each example's); the values are then checked
        // here with the option's name in the message.
        let mut cmd = clap::Command::new(name.to_string())
            .no_binary_name(true)
            .override_usage(format!("cargo run --release --example {name} -- [options]"));
        for o in COMMON.iter().chain(extra) {
            let arg = clap::Arg::new(o.name).long(o.name).help(o.help);
            cmd = cmd.arg(if o.takes_value {
                arg.num_args(1)
                    .value_name("VALUE")
                    .allow_hyphen_values(true)
            } else {
                arg.action(clap::ArgAction::SetTrue)
            });
        }
        let matches = cmd
            .try_get_matches_from(args)
            .map_err(|e| CliError(e.render().to_string().trim_end().to_string()))?;
        for o in COMMON.iter().chain(extra) {
            let key = o.name.to_string();
            if !o.takes_value {
                if matches.get_flag(o.name) {
                    out.flags.push(key.clone());
                    if key == "quick" {
                        out.quick = true;
                    }
                }
                continue;
            }
            let Some(v) = matches.get_one::<String>(o.name).cloned() else {
                continue;
            };
            match key.as_str() {
                "dx" => {
                    let x = parse_f64(&key, &v)?;
                    if x <= 0.0 {
                        return Err(CliError(format!("--dx must be > 0 m, got {v}")));
                    }
                    out.dx = Some(x);
                }
                "t-end" => {
                    let x = parse_f64(&key, &v)?;
                    if x <= 0.0 {
                        return Err(CliError(format!("--t-end must be > 0 s, got {v}")));
                    }
                    out.t_end = Some(x);
                }
                "out" => out.out = PathBuf::from(v),
                "kernel" => {
                    out.kernel = match v.as_str() {
                        "wendland" => KernelChoice::Wendland,
                        "cubic" => KernelChoice::Cubic,
                        _ => {
                            return Err(CliError(format!(
                                "--kernel must be wendland or cubic, got {v:?}"
                            )))
                        }
                    }
                }
                "threads" => {
                    let t = v.parse::<usize>().ok().filter(|&t| t > 0).ok_or_else(|| {
                        CliError(format!("--threads must be a positive integer, got {v:?}"))
                    })?;
                    out.threads = Some(t);
                }
                "memory-limit" => {
                    let l = v
                        .parse::<MemoryLimit>()
                        .map_err(|e| CliError(format!("--memory-limit: {e}")))?;
                    out.memory_limit = Some(l);
                }
                _ => {
                    out.values.insert(key, v);
                }
            }
        }
        Ok(out)
    }

    /// Whether a flag (e.g. `no-vtk`) was given.
    pub fn flag(&self, name: &str) -> bool {
        self.flags.iter().any(|f| f == name)
    }

    /// A number-valued option, or `default`.
    pub fn f64_or(&self, name: &str, default: f64) -> Result<f64, CliError> {
        self.values
            .get(name)
            .map_or(Ok(default), |v| parse_f64(name, v))
    }

    /// A positive number-valued option, or `default`.
    pub fn positive_or(&self, name: &str, default: f64) -> Result<f64, CliError> {
        let x = self.f64_or(name, default)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(CliError(format!("--{name} must be > 0, got {x}")))
        }
    }

    /// The wall model of `--boundary`, or `default`.
    pub fn boundary_or(
        &self,
        default: sph_core::BoundaryModel,
    ) -> Result<sph_core::BoundaryModel, CliError> {
        match self.values.get("boundary") {
            None => Ok(default),
            Some(v) => sph_core::BoundaryModel::parse(v).ok_or_else(|| {
                CliError(format!(
                    "--boundary: expected dbc, mdbc, mdbc-noslip or mdbc-freeslip, got {v:?}"
                ))
            }),
        }
    }

    /// A string-valued option, or `default`.
    pub fn str_or<'a>(&'a self, name: &str, default: &'a str) -> &'a str {
        self.values.get(name).map_or(default, |s| s.as_str())
    }

    /// A comma-separated list of numbers (e.g. `--level-probe 0.1,0.2`).
    pub fn list(&self, name: &str) -> Result<Vec<f64>, CliError> {
        match self.values.get(name) {
            None => Ok(Vec::new()),
            Some(v) => v.split(',').map(|s| parse_f64(name, s.trim())).collect(),
        }
    }

    /// Points given as `x:y;x:y;…` (e.g. `--pressure-probe 0.3429:0.01`), in m.
    pub fn points(&self, name: &str) -> Result<Vec<Vec<f64>>, CliError> {
        match self.values.get(name) {
            None => Ok(Vec::new()),
            Some(v) => v
                .split(';')
                .filter(|p| !p.trim().is_empty())
                .map(|p| {
                    p.split(':')
                        .map(|c| parse_f64(name, c.trim()))
                        .collect::<Result<Vec<f64>, _>>()
                })
                .collect(),
        }
    }

    /// Number of VTK frames to write (`--frames`, default 50; 0 with `--no-vtk`).
    pub fn frames(&self) -> Result<usize, CliError> {
        if self.flag("no-vtk") {
            return Ok(0);
        }
        let f = self.f64_or("frames", 50.0)?;
        if f < 0.0 || f.fract() != 0.0 {
            return Err(CliError(format!(
                "--frames must be a non-negative integer, got {f}"
            )));
        }
        Ok(f as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(args: &[&str]) -> Result<ExampleArgs, CliError> {
        let extra = [OptSpec {
            name: "column-width",
            takes_value: true,
            help: "",
        }];
        ExampleArgs::parse("demo", &extra, args.iter().map(|s| s.to_string()))
    }

    #[test]
    fn parses_common_and_extra_options() {
        let a = p(&[
            "--dx",
            "0.002",
            "--t-end=0.5",
            "--kernel",
            "cubic",
            "--quick",
            "--column-width",
            "0.1",
            "--threads",
            "2",
        ])
        .unwrap();
        assert_eq!(a.dx, Some(0.002));
        assert_eq!(a.t_end, Some(0.5));
        assert_eq!(a.kernel, KernelChoice::Cubic);
        assert!(a.quick);
        assert_eq!(a.threads, Some(2));
        assert_eq!(a.f64_or("column-width", 1.0).unwrap(), 0.1);
        assert_eq!(a.out, PathBuf::from("out/demo"));
    }

    #[test]
    fn probe_points_parse_and_bad_coordinates_are_named() {
        let extra = [OptSpec {
            name: "pressure-probe",
            takes_value: true,
            help: "",
        }];
        let a = ExampleArgs::parse(
            "demo",
            &extra,
            ["--pressure-probe", "0.3:0.01;0.5:0.02"]
                .iter()
                .map(|s| s.to_string()),
        )
        .unwrap();
        assert_eq!(
            a.points("pressure-probe").unwrap(),
            vec![vec![0.3, 0.01], vec![0.5, 0.02]]
        );
        let a = ExampleArgs::parse(
            "demo",
            &extra,
            ["--pressure-probe", "0.3:x"].iter().map(|s| s.to_string()),
        )
        .unwrap();
        assert!(a
            .points("pressure-probe")
            .unwrap_err()
            .0
            .contains("--pressure-probe"));
    }

    #[test]
    fn bad_values_name_the_option() {
        assert!(p(&["--dx", "-1"]).unwrap_err().0.contains("--dx"));
        assert!(p(&["--dx", "abc"]).unwrap_err().0.contains("\"abc\""));
        assert!(p(&["--kernel", "gauss"]).unwrap_err().0.contains("gauss"));
        assert!(p(&["--bogus"]).unwrap_err().0.contains("--bogus"));
        assert!(p(&["--threads", "0"]).unwrap_err().0.contains("--threads"));
        assert!(p(&["--dx"]).unwrap_err().0.contains("value is required"));
    }
}
