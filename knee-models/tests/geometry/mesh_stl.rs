//! STL reading: binary and ASCII round trips, the shared meshes, and bad files.

use crate::mesh_common;

use knee_models::mesh::{Mesh, StlError, parse_stl, read_stl};
use mesh_common::{fixture, height_mesh, shared_meshes};
use nalgebra::Vector3;

fn sample() -> Mesh {
    height_mesh(
        0.01,
        4,
        |u, w| 3.0 * u * u - w * 0.1,
        |u, w, h| Vector3::new(u, h, w),
        Vector3::y(),
    )
}

#[test]
fn binary_and_ascii_round_trip() {
    let m = sample();
    let b = parse_stl(&m.to_binary(), "mem.stl").unwrap();
    assert_eq!(b.len(), 32);
    // Binary stores f32: within half an f32 ulp of 0.01 m.
    for (x, y) in b.triangles.iter().flatten().zip(m.triangles.iter().flatten()) {
        assert!((x - y).norm() < 1e-9);
    }
    let a = parse_stl(m.to_ascii("sample").as_bytes(), "mem.stl").unwrap();
    assert_eq!(a, m, "ASCII keeps full precision");
}

#[test]
fn a_binary_file_whose_header_starts_with_solid_is_read_as_binary() {
    let mut bytes = sample().to_binary();
    bytes[..6].copy_from_slice(b"solid ");
    assert_eq!(parse_stl(&bytes, "x.stl").unwrap().len(), 32);
    // Truncated, it is still reported as a truncated binary file, not bad ASCII.
    let e = parse_stl(&bytes[..bytes.len() - 10], "x.stl").unwrap_err();
    assert!(matches!(e, StlError::Truncated { count: 32, .. }), "{e}");
    // And a stray non-UTF-8 byte in an ASCII solid's name is tolerated.
    let mut latin1 = sample().to_ascii("caf").into_bytes();
    latin1.insert(9, 0xE9);
    assert_eq!(parse_stl(&latin1, "l.stl").unwrap().len(), 32);
}

#[test]
fn truncated_and_garbled_files_are_errors_naming_the_file() {
    let bin = sample().to_binary();
    let e = parse_stl(&bin[..bin.len() - 7], "cut.stl").unwrap_err();
    assert!(
        matches!(e, StlError::Truncated { count: 32, found, .. } if found == bin.len() as u64 - 7),
        "{e}"
    );
    assert!(e.to_string().starts_with("cut.stl: truncated binary STL"), "{e}");

    let e = parse_stl(b"", "empty.stl").unwrap_err();
    assert!(matches!(e, StlError::NotStl { .. }), "{e}");

    let ascii = sample().to_ascii("s");
    let cut = &ascii[..ascii.len() / 2];
    let e = parse_stl(cut.as_bytes(), "half.stl").unwrap_err().to_string();
    assert!(e.starts_with("half.stl:") && e.contains("without `endsolid`"), "{e}");

    let bad = ascii.replacen("vertex ", "vertex 1.0x ", 1);
    let e = parse_stl(bad.as_bytes(), "bad.stl").unwrap_err().to_string();
    assert!(e.starts_with("bad.stl:4:"), "{e}");

    let two = ascii.replacen("      vertex", "      # vertex", 1);
    let e = parse_stl(two.as_bytes(), "two.stl").unwrap_err().to_string();
    assert!(e.contains("two.stl:4: unexpected `#`"), "{e}");

    let first = ascii.lines().nth(3).unwrap();
    let nan = ascii.replacen(first, "      vertex NaN 0 0", 1);
    let e = parse_stl(nan.as_bytes(), "nan.stl").unwrap_err().to_string();
    assert!(e.contains("not a"), "{e}");

    let mut binnan = bin.clone();
    binnan[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
    assert!(matches!(
        parse_stl(&binnan, "n.stl").unwrap_err(),
        StlError::NonFinite { triangle: 0, .. }
    ));

    let e = read_stl("/nonexistent/femur.stl").unwrap_err().to_string();
    assert!(e.starts_with("/nonexistent/femur.stl:"), "{e}");
}

#[test]
fn arbitrary_bytes_never_panic() {
    // A fixed pseudo-random sweep (SplitMix64) over sizes and contents, including
    // ones that claim a binary count or start with `solid`.
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let ascii = sample().to_ascii("s").into_bytes();
    for case in 0..400 {
        let len = (next() % 400) as usize;
        let mut bytes: Vec<u8> = match case % 3 {
            0 => (0..len).map(|_| next() as u8).collect(),
            1 => ascii[..len.min(ascii.len())].to_vec(),
            _ => {
                let mut b = b"solid x\n".to_vec();
                let alphabet = b" facetnormalvertexoutlopend0123456789.-e\n";
                b.extend((0..len).map(|_| alphabet[(next() % alphabet.len() as u64) as usize]));
                b
            }
        };
        if case % 7 == 0 && bytes.len() >= 84 {
            let count = ((bytes.len() - 84) / 50) as u32;
            bytes[80..84].copy_from_slice(&count.to_le_bytes());
        }
        let _ = parse_stl(&bytes, "fuzz.stl");
    }
}

#[test]
fn the_fixture_reads() {
    let m = read_stl(fixture("dm_insert_medial_crop.stl")).unwrap();
    assert_eq!(m.len(), 584);
}

#[test]
fn the_shared_meshes_read_when_present() {
    // Where ../shared is absent this checks nothing; the fixture test above stands in.
    let Some(dir) = shared_meshes() else { return };
    for (file, count) in [
        ("DM_Tibial_Insert_contact.stl", 15042),
        ("DM_Femoral_Component_contact.stl", 24960),
        ("lenhart2015-R-tibia-cartilage.stl", 8602),
    ] {
        let m = read_stl(dir.join(file)).unwrap();
        assert_eq!(m.len(), count, "{file}");
        let (lo, hi) = m.bounds().unwrap();
        assert!((hi - lo).norm() < 0.2, "{file}: metres, not millimetres");
    }
}

#[test]
fn an_upper_case_ascii_stl_is_read_as_ascii() {
    let m = sample();
    let upper = m.to_ascii("sample").to_uppercase();
    assert!(upper.starts_with("SOLID SAMPLE\n  FACET NORMAL"));
    assert_eq!(parse_stl(upper.as_bytes(), "upper.stl").unwrap(), m);
    // Broken, it is reported as ASCII at its line, not as a binary count.
    let bad = upper.replacen("VERTEX ", "VERTEX 1.0X ", 1);
    let e = parse_stl(bad.as_bytes(), "upper.stl").unwrap_err().to_string();
    assert!(e.starts_with("upper.stl:4:"), "{e}");
    // Text that is not an STL at all is called text.
    let prose = "These are not the triangles you are looking for.\n".repeat(4);
    let e = parse_stl(prose.as_bytes(), "prose.stl").unwrap_err();
    assert!(matches!(e, StlError::NotStl { .. }), "{e}");
    assert!(e.to_string().contains("it is text"), "{e}");
}

#[test]
fn a_binary_stl_longer_than_its_count_is_refused_as_trailing_bytes() {
    let mut bin = sample().to_binary();
    bin.extend_from_slice(&[0; 7]);
    let e = parse_stl(&bin, "long.stl").unwrap_err();
    assert!(matches!(e, StlError::TrailingBytes { count: 32, .. }), "{e}");
    let shown = e.to_string();
    assert!(
        shown.starts_with("long.stl: binary STL with 7 bytes after its 32 triangles"),
        "{shown}"
    );
    assert!(!shown.contains("truncated"), "{shown}");
}

#[test]
fn a_read_stops_at_its_size_limit() {
    use knee_models::mesh::MAX_STL_BYTES;
    // A device that never ends: refused once the limit is read, not read forever.
    let start = std::time::Instant::now();
    let e = read_stl("/dev/zero").unwrap_err().to_string();
    assert!(e.starts_with("/dev/zero: no end after the 256 MiB limit"), "{e}");
    assert!(start.elapsed().as_secs() < 30, "{:?}", start.elapsed());
    // A regular file past the limit is refused by its size, unread (sparse here).
    let path = std::env::temp_dir().join(format!("huge-{}.stl", std::process::id()));
    std::fs::File::create(&path)
        .unwrap()
        .set_len(MAX_STL_BYTES + 1)
        .unwrap();
    let e = read_stl(&path).unwrap_err().to_string();
    std::fs::remove_file(&path).unwrap();
    assert!(e.contains("256 MiB is more than the 256 MiB limit"), "{e}");
}
