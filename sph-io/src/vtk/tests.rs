use super::*;
use crate::base64;

/// A minimal, strict XML parser for the tests: elements, attributes, text,
/// the `<?xml ...?>` declaration and the five predefined entities. Anything
/// malformed (unclosed or mismatched tags, unquoted attributes, stray `<` or
/// `&`, content after the root) is an error.
#[derive(Debug)]
struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Element>,
    text: String,
}

impl Element {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
    fn child(&self, name: &str) -> &Element {
        self.children
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("<{}> has no <{name}>", self.name))
    }
    fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

fn unescape(s: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let end = rest[i..].find(';').ok_or("unterminated entity")? + i;
        out.push(match &rest[i + 1..end] {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "apos" => '\'',
            e => return Err(format!("unknown entity &{e};")),
        });
        rest = &rest[end + 1..];
    }
    if rest.contains('<') {
        return Err("stray '<'".into());
    }
    out.push_str(rest);
    Ok(out)
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | ':')
}

fn parse_xml(doc: &str) -> Result<Element, String> {
    let mut s = doc.trim_start();
    if let Some(rest) = s.strip_prefix("<?xml") {
        let end = rest.find("?>").ok_or("unterminated declaration")?;
        s = rest[end + 2..].trim_start();
    }
    let (root, rest) = parse_element(s)?;
    if !rest.trim().is_empty() {
        return Err(format!(
            "content after root element: {:?}",
            &rest[..rest.len().min(40)]
        ));
    }
    Ok(root)
}

fn parse_element(s: &str) -> Result<(Element, &str), String> {
    let s = s.strip_prefix('<').ok_or("expected '<'")?;
    let name_len = s.find(|c: char| !is_name_char(c)).ok_or("eof in tag")?;
    if name_len == 0 {
        return Err("empty tag name".into());
    }
    let name = s[..name_len].to_string();
    let mut s = &s[name_len..];
    let mut attrs = Vec::new();
    loop {
        let t = s.trim_start();
        if let Some(rest) = t.strip_prefix("/>") {
            let el = Element {
                name,
                attrs,
                children: vec![],
                text: String::new(),
            };
            return Ok((el, rest));
        }
        if let Some(rest) = t.strip_prefix('>') {
            s = rest;
            break;
        }
        if t.len() == s.len() {
            return Err(format!("missing whitespace before attribute in <{name}>"));
        }
        let klen = t
            .find(|c: char| !is_name_char(c))
            .ok_or("eof in attribute")?;
        if klen == 0 {
            return Err(format!(
                "bad attribute in <{name}>: {:?}",
                &t[..t.len().min(20)]
            ));
        }
        let key = t[..klen].to_string();
        let t = t[klen..]
            .trim_start()
            .strip_prefix('=')
            .ok_or("expected '='")?;
        let t = t
            .trim_start()
            .strip_prefix('"')
            .ok_or("attribute value not quoted")?;
        let end = t.find('"').ok_or("unterminated attribute value")?;
        if attrs.iter().any(|(k, _)| *k == key) {
            return Err(format!("duplicate attribute {key}"));
        }
        attrs.push((key, unescape(&t[..end])?));
        s = &t[end + 1..];
    }
    let mut children = Vec::new();
    let mut text = String::new();
    loop {
        let lt = s.find('<').ok_or_else(|| format!("unclosed <{name}>"))?;
        text.push_str(&unescape(&s[..lt])?);
        s = &s[lt..];
        if let Some(rest) = s.strip_prefix("</") {
            let rest = rest.strip_prefix(name.as_str()).ok_or_else(|| {
                format!(
                    "mismatched closing tag for <{name}>: {:?}",
                    &rest[..rest.len().min(20)]
                )
            })?;
            let rest = rest
                .trim_start()
                .strip_prefix('>')
                .ok_or("bad closing tag")?;
            let el = Element {
                name,
                attrs,
                children,
                text,
            };
            return Ok((el, rest));
        }
        let (child, rest) = parse_element(s)?;
        children.push(child);
        s = rest;
    }
}

fn tmp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sph-io-test-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Decodes a binary data array: checks the UInt64 header and returns the
/// payload bytes.
fn payload(el: &Element) -> Vec<u8> {
    assert_eq!(el.attr("format"), Some("binary"));
    let bytes = base64::decode(&el.text).expect("valid base64");
    assert!(bytes.len() >= 8);
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    assert_eq!(n, bytes.len() - 8, "header counts the payload bytes");
    bytes[8..].to_vec()
}

fn f64s(bytes: &[u8]) -> Vec<f64> {
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn vtu_structure_and_exact_round_trip() {
    let dir = tmp_dir("vtu");
    let path = dir.join("small.vtu");
    let positions = [
        [0.0, 0.0, 0.0],
        [0.1, 0.2, 0.0],
        [1.0 / 3.0, -2.5e-7, 0.0],
        [f64::MAX, f64::MIN_POSITIVE, -0.0],
        [1e300, 7.0, 0.5],
    ];
    let rho = [1000.0, 999.987654321, 1000.0 / 7.0, f64::NAN, -1.0];
    let phase = [0u32, 1, 2, u32::MAX, 7];
    let vel = [
        [1.0, 2.0, 3.0],
        [0.1, 0.2, 0.3],
        [0.0; 3],
        [-1.0, -2.0, -3.0],
        [9.0, 8.0, 7.0],
    ];
    let data = [
        PointData::Scalar {
            name: "density",
            values: &rho,
        },
        PointData::ScalarU32 {
            name: "phase & id",
            values: &phase,
        },
        PointData::Vector {
            name: "velocity",
            values: &vel,
        },
    ];
    write_vtu(&path, &positions, &data).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let root = parse_xml(&text).expect("well-formed XML");

    assert_eq!(root.name, "VTKFile");
    assert_eq!(root.attr("type"), Some("UnstructuredGrid"));
    assert_eq!(root.attr("header_type"), Some("UInt64"));
    assert_eq!(root.attr("byte_order"), Some("LittleEndian"));
    let piece = root.child("UnstructuredGrid").child("Piece");
    assert_eq!(piece.attr("NumberOfPoints"), Some("5"));
    assert_eq!(piece.attr("NumberOfCells"), Some("5"));

    let pd = piece.child("PointData");
    assert_eq!(pd.attr("Scalars"), Some("density"));
    assert_eq!(pd.attr("Vectors"), Some("velocity"));
    let arrays: Vec<&Element> = pd.children_named("DataArray").collect();
    assert_eq!(arrays.len(), 3);

    assert_eq!(arrays[0].attr("Name"), Some("density"));
    assert_eq!(arrays[0].attr("type"), Some("Float64"));
    assert_eq!(arrays[0].attr("NumberOfComponents"), Some("1"));
    let got = f64s(&payload(arrays[0]));
    assert_eq!(got.len(), 5);
    for (g, r) in got.iter().zip(&rho) {
        assert_eq!(g.to_bits(), r.to_bits(), "bit-exact f64");
    }

    assert_eq!(
        arrays[1].attr("Name"),
        Some("phase & id"),
        "name is XML-escaped"
    );
    assert_eq!(arrays[1].attr("type"), Some("UInt32"));
    assert_eq!(arrays[1].attr("NumberOfComponents"), Some("1"));
    let got: Vec<u32> = payload(arrays[1])
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(got, phase);

    assert_eq!(arrays[2].attr("Name"), Some("velocity"));
    assert_eq!(arrays[2].attr("NumberOfComponents"), Some("3"));
    let got = f64s(&payload(arrays[2]));
    let want: Vec<f64> = vel.iter().flatten().copied().collect();
    assert_eq!(got, want);

    let pts = piece.child("Points").child("DataArray");
    assert_eq!(pts.attr("type"), Some("Float64"));
    assert_eq!(pts.attr("NumberOfComponents"), Some("3"));
    let got = f64s(&payload(pts));
    let want: Vec<f64> = positions.iter().flatten().copied().collect();
    assert_eq!(got.len(), 15);
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g.to_bits(), w.to_bits());
    }

    let cells: Vec<&Element> = piece.child("Cells").children_named("DataArray").collect();
    let by_name = |n: &str| *cells.iter().find(|c| c.attr("Name") == Some(n)).unwrap();
    let i64s = |el: &Element| -> Vec<i64> {
        payload(el)
            .chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    };
    assert_eq!(i64s(by_name("connectivity")), vec![0, 1, 2, 3, 4]);
    assert_eq!(i64s(by_name("offsets")), vec![1, 2, 3, 4, 5]);
    assert_eq!(payload(by_name("types")), vec![1u8; 5], "VTK_VERTEX cells");

    // No temporary file is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn vtu_with_no_points_is_valid() {
    let dir = tmp_dir("vtu-empty");
    let path = dir.join("empty.vtu");
    write_vtu(
        &path,
        &[],
        &[PointData::Scalar {
            name: "p",
            values: &[],
        }],
    )
    .unwrap();
    let root = parse_xml(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let piece = root.child("UnstructuredGrid").child("Piece");
    assert_eq!(piece.attr("NumberOfPoints"), Some("0"));
    let arr = piece.child("PointData").child("DataArray");
    assert!(payload(arr).is_empty());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn vtu_errors() {
    let dir = tmp_dir("vtu-err");
    let path = dir.join("bad.vtu");
    let pos = [[0.0; 3]; 3];
    let short = [1.0, 2.0];
    match write_vtu(
        &path,
        &pos,
        &[PointData::Scalar {
            name: "pressure",
            values: &short,
        }],
    ) {
        Err(IoError::LengthMismatch {
            field,
            expected,
            actual,
        }) => {
            assert_eq!((field.as_str(), expected, actual), ("pressure", 3, 2));
        }
        other => panic!("expected LengthMismatch, got {other:?}"),
    }
    let v = [[0.0; 3]; 4];
    let err = write_vtu(
        &path,
        &pos,
        &[PointData::Vector {
            name: "u",
            values: &v,
        }],
    )
    .unwrap_err();
    assert!(err.to_string().contains("`u`"), "{err}");
    let ok = [0.0; 3];
    let dup = [
        PointData::Scalar {
            name: "a",
            values: &ok,
        },
        PointData::Scalar {
            name: "a",
            values: &ok,
        },
    ];
    assert!(matches!(
        write_vtu(&path, &pos, &dup),
        Err(IoError::InvalidParameter(_))
    ));
    let empty = [PointData::Scalar {
        name: " ",
        values: &ok,
    }];
    assert!(matches!(
        write_vtu(&path, &pos, &empty),
        Err(IoError::InvalidParameter(_))
    ));
    assert!(!path.exists(), "nothing written on validation errors");

    let missing = dir.join("no/such/dir/x.vtu");
    match write_vtu(&missing, &pos, &[]) {
        Err(IoError::Io { path, .. }) => assert_eq!(path, missing),
        other => panic!("expected Io error, got {other:?}"),
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn pvd_lists_every_frame_with_its_time() {
    let dir = tmp_dir("pvd").join("nested/out");
    let mut series = PvdSeries::new(&dir, "dam").unwrap();
    assert!(dir.is_dir());
    assert_eq!(series.frames(), 0);
    let times = [0.0, 0.005, 0.1 + 0.2, 1.25e-7];
    for (k, &t) in times.iter().enumerate() {
        let pos = vec![[k as f64, 0.0, 0.0]; k + 1];
        let p = vec![t; k + 1];
        let path = series
            .write_frame(
                t,
                &pos,
                &[PointData::Scalar {
                    name: "p",
                    values: &p,
                }],
            )
            .unwrap();
        assert_eq!(path, dir.join(format!("dam_{k:05}.vtu")));
        assert!(path.is_file());
        assert_eq!(series.frames(), k + 1);

        // The collection is valid after every frame and lists all of them.
        let pvd = std::fs::read_to_string(series.pvd_path()).unwrap();
        let root = parse_xml(&pvd).unwrap();
        assert_eq!(root.attr("type"), Some("Collection"));
        let sets: Vec<&Element> = root.child("Collection").children_named("DataSet").collect();
        assert_eq!(sets.len(), k + 1);
        for (j, s) in sets.iter().enumerate() {
            let ts: f64 = s.attr("timestep").unwrap().parse().unwrap();
            assert_eq!(ts, times[j], "time round-trips exactly");
            assert_eq!(s.attr("file"), Some(format!("dam_{j:05}.vtu").as_str()));
        }
    }

    // A failed frame is not counted and does not change the collection.
    let before = std::fs::read_to_string(series.pvd_path()).unwrap();
    assert!(series.write_frame(f64::NAN, &[], &[]).is_err());
    let bad = [PointData::Scalar {
        name: "p",
        values: &[1.0],
    }];
    assert!(series.write_frame(1.0, &[], &bad).is_err());
    assert_eq!(series.frames(), times.len());
    assert_eq!(std::fs::read_to_string(series.pvd_path()).unwrap(), before);

    std::fs::remove_dir_all(tmp_dir("pvd")).ok();
}

#[test]
fn pvd_rejects_bad_base_names() {
    let dir = tmp_dir("pvd-names");
    for bad in ["", "a/b", "..", "x\ny", "a\\b"] {
        assert!(
            matches!(PvdSeries::new(&dir, bad), Err(IoError::InvalidParameter(_))),
            "{bad:?}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn xml_parser_rejects_malformed_documents() {
    assert!(parse_xml("<a><b></a>").is_err());
    assert!(parse_xml("<a x=1/>").is_err());
    assert!(parse_xml("<a/><b/>").is_err());
    assert!(parse_xml("<a>&bogus;</a>").is_err());
    assert!(parse_xml("<a x=\"1\"y=\"2\"/>").is_err());
    assert!(parse_xml("<?xml version=\"1.0\"?>\n<a x=\"&lt;\"><b/>t</a>\n").is_ok());
}

#[test]
fn pvtu_lists_its_pieces_and_the_arrays_of_the_pieces() {
    let dir = tmp_dir("pvtu");
    let rho = [1000.0];
    let data = [
        PointData::Scalar {
            name: "density",
            values: &rho,
        },
        PointData::Vector {
            name: "velocity",
            values: &[[0.0; 3]],
        },
    ];
    let pieces = vec!["a_0.vtu".to_string(), "a_1.vtu".to_string()];
    let path = dir.join("a.pvtu");
    write_pvtu(&path, &pieces, &data).unwrap();
    let root = parse_xml(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(root.attr("type"), Some("PUnstructuredGrid"));
    let grid = root.child("PUnstructuredGrid");
    let sources: Vec<_> = grid
        .children
        .iter()
        .filter(|c| c.name == "Piece")
        .map(|c| c.attr("Source").unwrap().to_string())
        .collect();
    assert_eq!(sources, pieces);
    let arrays: Vec<_> = grid
        .child("PPointData")
        .children
        .iter()
        .map(|c| {
            (
                c.attr("Name").unwrap().to_string(),
                c.attr("NumberOfComponents").unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(
        arrays,
        [
            ("density".into(), "1".into()),
            ("velocity".into(), "3".into())
        ]
    );
    assert!(write_pvtu(&path, &[], &data).is_err());
    let mut series = PvdSeries::new(&dir, "a").unwrap();
    series.add_frame_file(0.5, "a.pvtu").unwrap();
    let pvd = std::fs::read_to_string(series.pvd_path()).unwrap();
    assert!(pvd.contains("file=\"a.pvtu\""), "{pvd}");
    std::fs::remove_dir_all(&dir).ok();
}
