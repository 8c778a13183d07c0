//! STL files, ASCII and binary, read into the kernel's triangles (`silodem_core::Mesh`
//! takes corners as data). STL stores single-precision corners; each is widened to f64
//! exactly, then scaled and offset, so corners with equal bits in the file stay equal
//! and weld. The facet normals in the file are not read: the shell is two-sided.

use silodem_core::ConfigError;
use std::path::Path;

/// Corners of one triangle, m.
pub type Triangle = [[f64; 3]; 3];

/// The triangles of the STL file at `path`, each corner `scale` × (file value) +
/// `offset`. `field` names the scene field in errors (`meshes[0].stl`).
pub fn read(
    path: &str,
    scale: f64,
    offset: [f64; 3],
    field: &str,
) -> Result<Vec<Triangle>, ConfigError> {
    let bytes = std::fs::read(Path::new(path))
        .map_err(|e| ConfigError::new(field, path, format!("a readable STL file ({e})")))?;
    let raw = parse(&bytes)
        .map_err(|why| ConfigError::new(field, path, format!("an STL file: {why}")))?;
    let place = |c: [f32; 3]| {
        let mut p = [0.0; 3];
        for k in 0..3 {
            p[k] = f64::from(c[k]) * scale + offset[k];
        }
        p
    };
    Ok(raw.into_iter().map(|t| t.map(place)).collect())
}

/// The corners of every facet, as stored. Binary when the size is that of a binary file
/// with the count its header gives (ASCII files begin with `solid`, but so do some
/// binary ones); ASCII otherwise.
pub fn parse(bytes: &[u8]) -> Result<Vec<[[f32; 3]; 3]>, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len()) {
            return Ok(binary(&bytes[84..], n));
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        "neither a binary STL (size 84 + 50 × its facet count) nor ASCII text".to_string()
    })?;
    ascii(text)
}

fn binary(body: &[u8], n: usize) -> Vec<[[f32; 3]; 3]> {
    let f = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    (0..n)
        .map(|k| {
            // 12 bytes of normal, three corners of 12 bytes, 2 bytes of attributes.
            let facet = &body[50 * k + 12..50 * k + 48];
            let c = |i: usize| {
                let v = &facet[12 * i..12 * i + 12];
                [f(&v[0..4]), f(&v[4..8]), f(&v[8..12])]
            };
            [c(0), c(1), c(2)]
        })
        .collect()
}

fn ascii(text: &str) -> Result<Vec<[[f32; 3]; 3]>, String> {
    let mut out = Vec::new();
    let mut corners: Vec<[f32; 3]> = Vec::with_capacity(3);
    let mut seen_solid = false;
    let mut in_facet = false;
    for (k, line) in text.lines().enumerate() {
        let at = |why: &str| format!("line {}: {why}: `{}`", k + 1, line.trim());
        let mut words = line.split_whitespace();
        let Some(word) = words.next() else { continue };
        match word {
            "solid" if !seen_solid => seen_solid = true,
            "facet" => {
                if in_facet {
                    return Err(at("a facet inside a facet"));
                }
                in_facet = true;
                corners.clear();
            }
            "outer" | "endloop" => {}
            "vertex" => {
                if !in_facet {
                    return Err(at("a vertex outside a facet"));
                }
                let v: Vec<f32> = words
                    .map(|w| w.parse::<f32>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| at("a vertex that is not three numbers"))?;
                if v.len() != 3 || !v.iter().all(|x| x.is_finite()) {
                    return Err(at("a vertex that is not three finite numbers"));
                }
                if corners.len() == 3 {
                    return Err(at("a fourth vertex in a facet"));
                }
                corners.push([v[0], v[1], v[2]]);
            }
            "endfacet" => {
                if corners.len() != 3 {
                    return Err(at(&format!("a facet with {} vertices (3 needed)", corners.len())));
                }
                out.push([corners[0], corners[1], corners[2]]);
                in_facet = false;
            }
            "endsolid" => break,
            _ => return Err(at("not an STL keyword (solid, facet, outer loop, vertex, endloop, endfacet, endsolid)")),
        }
    }
    if !seen_solid {
        return Err("no `solid` line".into());
    }
    if in_facet {
        return Err("the file ends inside a facet".into());
    }
    if out.is_empty() {
        return Err("no facet".into());
    }
    Ok(out)
}

/// The triangles as an ASCII STL (corners rounded to f32, as STL stores them).
pub fn write_ascii(name: &str, triangles: &[Triangle]) -> String {
    let mut s = format!("solid {name}\n");
    for t in triangles {
        s.push_str("  facet normal 0 0 0\n    outer loop\n");
        for c in t {
            s.push_str(&format!(
                "      vertex {:e} {:e} {:e}\n",
                c[0] as f32, c[1] as f32, c[2] as f32
            ));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str(&format!("endsolid {name}\n"));
    s
}

/// The triangles as a binary STL.
pub fn write_binary(triangles: &[Triangle]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        b.extend_from_slice(&[0u8; 12]);
        for c in t {
            for x in c {
                b.extend_from_slice(&(*x as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<Triangle> {
        vec![
            [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.01, 0.01, 0.0]],
            [[0.0, 0.0, 0.0], [0.01, 0.01, 0.0], [0.0, 0.01, 0.0]],
        ]
    }

    #[test]
    fn ascii_and_binary_give_the_same_corners() {
        let a = parse(write_ascii("sq", &square()).as_bytes()).unwrap();
        let b = parse(&write_binary(&square())).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.len(), 2);
        assert_eq!(a[0][1], [0.01f32, 0.0, 0.0]);
    }

    #[test]
    fn a_broken_ascii_file_names_its_line() {
        let text = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 zero\n";
        let e = parse(text.as_bytes()).unwrap_err();
        assert!(
            e.starts_with("line 5: a vertex that is not three numbers"),
            "{e}"
        );
        let e =
            parse(b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\n")
                .unwrap_err();
        assert!(e.starts_with("line 6: a facet with 1 vertices"), "{e}");
        assert_eq!(
            parse(b"solid empty\nendsolid empty\n").unwrap_err(),
            "no facet"
        );
        assert!(parse(&[0xff, 0xfe, 0x00])
            .unwrap_err()
            .starts_with("neither"));
    }
}
