//! STL reading and writing, binary and ASCII.

use std::path::Path;

use nalgebra::Vector3;

use crate::read_limit::read_at_most;

/// A triangle soup: the vertices of each facet. The stored facet normals are
/// ignored; normals come from the vertices (counter-clockwise = outward), which
/// the shared meshes honour and which cannot disagree with the geometry.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// The triangles.
    pub triangles: Vec<[Vector3<f64>; 3]>,
}

/// Why an STL file could not be read. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum StlError {
    /// The file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A binary STL shorter than its triangle count needs.
    #[error(
        "{file}: truncated binary STL: the header announces {count} triangles ({expected} bytes), the file has {found} bytes"
    )]
    Truncated {
        /// The file.
        file: String,
        /// The triangle count in the header.
        count: u32,
        /// The size that count needs.
        expected: u64,
        /// The actual size.
        found: u64,
    },
    /// A binary STL longer than its triangle count needs. Refused, not read
    /// with a warning: the count or the file is wrong, and reading the
    /// count's triangles would drop the rest without a word.
    #[error(
        "{file}: binary STL with {} bytes after its {count} triangles (the header's count needs {expected} bytes, the file has {found}): the count or the file is wrong",
        found - expected
    )]
    TrailingBytes {
        /// The file.
        file: String,
        /// The triangle count in the header.
        count: u32,
        /// The size that count needs.
        expected: u64,
        /// The actual size.
        found: u64,
    },
    /// An ASCII STL that does not follow the grammar.
    #[error("{file}:{line}: {message}")]
    Ascii {
        /// The file.
        file: String,
        /// The 1-based line.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// Neither a binary STL (too short, or the size does not match) nor ASCII.
    #[error("{file}: not an STL file: {message}")]
    NotStl {
        /// The file.
        file: String,
        /// Why.
        message: String,
    },
    /// A coordinate that is NaN or infinite.
    #[error("{file}: triangle {triangle} has a coordinate that is not finite")]
    NonFinite {
        /// The file.
        file: String,
        /// The 0-based triangle.
        triangle: usize,
    },
}

impl Mesh {
    /// The number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether there are no triangles.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The unit normal of triangle `i` from its vertex order (zero for a degenerate one)
    /// and its area.
    pub fn normal_area(t: &[Vector3<f64>; 3]) -> (Vector3<f64>, f64) {
        let c = (t[1] - t[0]).cross(&(t[2] - t[0]));
        let n = c.norm();
        if n > 0.0 {
            (c / n, 0.5 * n)
        } else {
            (Vector3::zeros(), 0.0)
        }
    }

    /// The mesh with every vertex mapped by `f`.
    pub fn map(&self, f: impl Fn(&Vector3<f64>) -> Vector3<f64>) -> Mesh {
        Mesh {
            triangles: self.triangles.iter().map(|t| [f(&t[0]), f(&t[1]), f(&t[2])]).collect(),
        }
    }

    /// The axis-aligned bounds `(min, max)`; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let mut it = self.triangles.iter().flatten();
        let first = *it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p))))
    }

    /// Binary STL bytes.
    pub fn to_binary(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(84 + 50 * self.len());
        let mut header = [b' '; 80];
        header[..14].copy_from_slice(b"binary kane   ");
        out.extend_from_slice(&header);
        out.extend_from_slice(&(self.len() as u32).to_le_bytes());
        for t in &self.triangles {
            let (n, _) = Mesh::normal_area(t);
            for v in std::iter::once(&n).chain(t.iter()) {
                for k in 0..3 {
                    out.extend_from_slice(&(v[k] as f32).to_le_bytes());
                }
            }
            out.extend_from_slice(&[0, 0]);
        }
        out
    }

    /// ASCII STL text (full `f64` precision).
    pub fn to_ascii(&self, name: &str) -> String {
        use std::fmt::Write;
        let mut s = format!("solid {name}\n");
        for t in &self.triangles {
            let (n, _) = Mesh::normal_area(t);
            let _ = writeln!(s, "  facet normal {:e} {:e} {:e}\n    outer loop", n.x, n.y, n.z);
            for v in t {
                let _ = writeln!(s, "      vertex {:e} {:e} {:e}", v.x, v.y, v.z);
            }
            s.push_str("    endloop\n  endfacet\n");
        }
        let _ = writeln!(s, "endsolid {name}");
        s
    }
}

/// The largest STL file read (256 MiB): five million binary triangles, a
/// million ASCII ones, well past a knee's meshes.
pub const MAX_STL_BYTES: u64 = 256 << 20;

/// Reads an STL file, binary or ASCII, of at most [`MAX_STL_BYTES`].
pub fn read_stl(path: impl AsRef<Path>) -> Result<Mesh, StlError> {
    let file = path.as_ref().display().to_string();
    let bytes = read_at_most(path.as_ref(), MAX_STL_BYTES).map_err(|source| StlError::Io {
        file: file.clone(),
        source,
    })?;
    parse_stl(&bytes, &file)
}

/// Parses STL bytes; `file` names them in errors. A file is binary when its size is
/// exactly `84 + 50 n` for the `n` in its header; otherwise it must be ASCII
/// (starting with `solid`, in any case). Binary files may also start with `solid`,
/// so the size decides first.
pub fn parse_stl(bytes: &[u8], file: &str) -> Result<Mesh, StlError> {
    let binary_count = (bytes.len() >= 84).then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]));
    // Text: no control bytes early on (binary facets always hold some: zero
    // attribute bytes, small floats).
    let text = {
        let head = &bytes[..bytes.len().min(4096)];
        head.iter().all(|&b| b >= 0x20 || matches!(b, b'\r' | b'\n' | b'\t'))
    };
    // Some exporters write the keywords in upper case (`SOLID`, `FACET NORMAL`).
    let starts_solid = text && {
        let start = bytes.trim_ascii_start();
        start.len() >= 5 && start[..5].eq_ignore_ascii_case(b"solid")
    };
    if let Some(count) = binary_count
        && 84 + 50 * count as u64 == bytes.len() as u64
    {
        match parse_binary(bytes, count, file) {
            // An ASCII file whose size happens to fit a binary count reads as garbage;
            // fall back to ASCII when that happens and the text says `solid`.
            Err(StlError::NonFinite { .. }) if starts_solid => {}
            result => return result,
        }
    }
    if starts_solid {
        // Lossy: a stray non-UTF-8 byte in a solid's name must not make the file unreadable.
        return parse_ascii(&String::from_utf8_lossy(bytes), file);
    }
    match binary_count {
        _ if bytes.is_empty() => Err(StlError::NotStl {
            file: file.into(),
            message: "the file is empty".into(),
        }),
        // Text is not a binary STL whatever its bytes 80-83 read as.
        _ if text => Err(StlError::NotStl {
            file: file.into(),
            message: "it is text, and an ASCII STL begins with `solid`".into(),
        }),
        Some(count) if 84 + 50 * count as u64 > bytes.len() as u64 => Err(StlError::Truncated {
            file: file.into(),
            count,
            expected: 84 + 50 * count as u64,
            found: bytes.len() as u64,
        }),
        Some(count) => Err(StlError::TrailingBytes {
            file: file.into(),
            count,
            expected: 84 + 50 * count as u64,
            found: bytes.len() as u64,
        }),
        None => Err(StlError::NotStl {
            file: file.into(),
            message: format!(
                "{} bytes is shorter than a binary header and it is not ASCII STL",
                bytes.len()
            ),
        }),
    }
}

fn parse_binary(bytes: &[u8], count: u32, file: &str) -> Result<Mesh, StlError> {
    let f32_at = |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64;
    let mut triangles = Vec::with_capacity(count as usize);
    for i in 0..count as usize {
        let base = 84 + 50 * i + 12;
        let v = |k: usize| {
            Vector3::new(
                f32_at(base + 12 * k),
                f32_at(base + 12 * k + 4),
                f32_at(base + 12 * k + 8),
            )
        };
        let t = [v(0), v(1), v(2)];
        if t.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(StlError::NonFinite {
                file: file.into(),
                triangle: i,
            });
        }
        triangles.push(t);
    }
    Ok(Mesh { triangles })
}

fn parse_ascii(text: &str, file: &str) -> Result<Mesh, StlError> {
    let err = |line: usize, message: String| StlError::Ascii {
        file: file.into(),
        line,
        message,
    };
    let mut triangles = Vec::new();
    let mut current: Vec<Vector3<f64>> = Vec::new();
    let mut in_facet = false;
    let mut ended = false;
    let mut last_line = 0;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        last_line = line;
        let mut words = raw.split_whitespace();
        let Some(word) = words.next() else { continue };
        let key = word.to_ascii_lowercase();
        match key.as_str() {
            "solid" if line == 1 || triangles.is_empty() && !in_facet => {}
            "facet" => {
                if in_facet {
                    return Err(err(line, "`facet` before the previous `endfacet`".into()));
                }
                in_facet = true;
                current.clear();
            }
            "outer" | "endloop" if in_facet => {}
            "vertex" if in_facet => {
                let coords: Vec<&str> = words.collect();
                if coords.len() != 3 {
                    return Err(err(line, format!("`vertex` needs 3 numbers, found {}", coords.len())));
                }
                let mut v = [0.0; 3];
                for (k, c) in coords.iter().enumerate() {
                    v[k] = c
                        .parse::<f64>()
                        .map_err(|_| err(line, format!("`{c}` is not a number")))?;
                    if !v[k].is_finite() {
                        return Err(err(line, format!("`{c}` is not a finite number")));
                    }
                }
                current.push(Vector3::from(v));
            }
            "endfacet" if in_facet => {
                if current.len() != 3 {
                    return Err(err(line, format!("a facet needs 3 vertices, found {}", current.len())));
                }
                triangles.push([current[0], current[1], current[2]]);
                in_facet = false;
            }
            "endsolid" => {
                if in_facet {
                    return Err(err(line, "`endsolid` inside a facet".into()));
                }
                ended = true;
                break;
            }
            _ => return Err(err(line, format!("unexpected `{word}`"))),
        }
    }
    if !ended {
        return Err(err(last_line, "the file ends without `endsolid` (truncated?)".into()));
    }
    Ok(Mesh { triangles })
}
