//! `beamfrac render`: PNG files of the requested size whose colours follow the heights, and
//! clean refusals.

use std::path::Path;

use crate::{assert_clean_error, beamfrac, beamfrac_ok, scratch};

/// Decodes a PNG (with the `png` crate, not our encoder) into width, height and RGB bytes.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn render_draws_the_crack_surface_and_the_broken_beams() {
    let dir = scratch("render");
    let run = dir.join("run");
    beamfrac_ok(&[
        "run",
        "-L",
        "6",
        "-D",
        "2",
        "-s",
        "4",
        "-q",
        "--out",
        run.to_str().unwrap(),
    ]);
    let surface = dir.join("surface.png");
    beamfrac_ok(&[
        "render",
        run.to_str().unwrap(),
        "--out",
        surface.to_str().unwrap(),
        "--width",
        "480",
        "--height",
        "360",
    ]);
    let (w, h, rgb) = decode(&surface);
    assert_eq!((w, h), (480, 360));
    let pixels: Vec<[u8; 3]> = rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let mut distinct = pixels.clone();
    distinct.sort();
    distinct.dedup();
    assert!(distinct.len() > 200, "{} colours", distinct.len());
    // viridis by height: the highest points yellow-green, the lowest blue-purple, both
    // present over a good number of pixels
    let yellowish = pixels
        .iter()
        .filter(|c| c[0] as i32 > c[2] as i32 + 60 && c[1] > 120)
        .count();
    let bluish = pixels
        .iter()
        .filter(|c| c[2] as i32 > c[0] as i32 + 30 && c[1] < 140)
        .count();
    assert!(yellowish > 200 && bluish > 200, "{yellowish} {bluish}");

    // the broken beams, coloured by step
    let beams = dir.join("beams.png");
    beamfrac_ok(&[
        "render",
        run.to_str().unwrap(),
        "--broken",
        "--out",
        beams.to_str().unwrap(),
    ]);
    let (w, h, rgb) = decode(&beams);
    assert_eq!((w, h), (900, 700));
    let mut distinct: Vec<&[u8]> = rgb.chunks_exact(3).collect();
    distinct.sort();
    distinct.dedup();
    assert!(distinct.len() > 100, "{} colours", distinct.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn render_refuses_bad_input() {
    let dir = scratch("render-bad");
    let png = dir.join("x.png");
    let p = png.to_str().unwrap();
    let missing = dir.join("missing");
    assert_clean_error(
        &beamfrac(&["render", missing.to_str().unwrap(), "--out", p]),
        "is not a directory",
    );
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_clean_error(
        &beamfrac(&["render", empty.to_str().unwrap(), "--out", p]),
        "no summary.json",
    );
    let run = dir.join("run");
    beamfrac_ok(&["run", "-L", "4", "-q", "--out", run.to_str().unwrap()]);
    let unfinished = dir.join("unfinished");
    std::fs::create_dir_all(&unfinished).unwrap();
    std::fs::copy(
        run.join("thresholds.json"),
        unfinished.join("thresholds.json"),
    )
    .unwrap();
    assert_clean_error(
        &beamfrac(&["render", unfinished.to_str().unwrap(), "--out", p]),
        "unfinished run",
    );
    assert_clean_error(
        &beamfrac(&["render", run.to_str().unwrap(), "--out", p, "--width", "50"]),
        "too small",
    );
    let txt = dir.join("x.txt");
    assert_clean_error(
        &beamfrac(&[
            "render",
            run.to_str().unwrap(),
            "--out",
            txt.to_str().unwrap(),
        ]),
        ".png",
    );
    assert!(!png.exists() && !txt.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
