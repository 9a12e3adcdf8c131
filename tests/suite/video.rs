//! Videos: the writer's formats by extension, frames in order, and the overlay.

use coverwright::video::{Frame, VideoError, VideoFormat, VideoWriter};
use std::path::Path;

/// A frame of one colour, with a square of another at `at` (so frames differ).
fn frame(at: u32) -> Frame {
    let (width, height) = (64, 48);
    let mut rgba = vec![0u8; (4 * width * height) as usize];
    for y in 0..height {
        for x in 0..width {
            let i = (4 * (y * width + x)) as usize;
            let inside = (at..at + 8).contains(&x) && (10..18).contains(&y);
            rgba[i..i + 4].copy_from_slice(if inside {
                &[250, 40, 90, 255]
            } else {
                &[40, 43, 48, 255]
            });
        }
    }
    Frame {
        width,
        height,
        rgba,
    }
}

#[test]
fn the_format_is_taken_from_the_path() {
    assert_eq!(
        VideoFormat::of(Path::new("a.gif")).unwrap(),
        VideoFormat::Gif
    );
    assert_eq!(
        VideoFormat::of(Path::new("a.MP4")).unwrap(),
        VideoFormat::Mp4
    );
    assert_eq!(
        VideoFormat::of(Path::new("frames")).unwrap(),
        VideoFormat::Frames
    );
    let err = VideoFormat::of(Path::new("a.avi")).unwrap_err();
    assert!(matches!(err, VideoError::UnknownFormat(_)));
    assert!(err.to_string().contains("a.avi"), "{err}");
}

#[test]
fn a_gif_holds_every_frame_in_order_and_appears_only_when_finished() {
    let dir = tempdir();
    let out = dir.join("test.gif");
    let mut writer = VideoWriter::create(&out, 64, 48, 10).unwrap();
    for k in 0..5 {
        writer.push(&frame(8 * k)).unwrap();
    }
    assert!(!out.exists(), "no half-written video in place");
    assert!(
        writer
            .push(&Frame {
                width: 3,
                height: 3,
                rgba: vec![0; 36]
            })
            .is_err()
    );
    writer.finish().unwrap();
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&out).unwrap())
        .unwrap();
    let (mut squares, mut delays) = (Vec::new(), Vec::new());
    while let Some(f) = decoder.read_next_frame().unwrap() {
        delays.push(f.delay);
        assert_eq!((f.width, f.height), (64, 48));
        // Where the pink square is in this frame.
        let x = (0..64)
            .find(|&x| f.buffer[4 * (12 * 64 + x)] > 200)
            .unwrap();
        squares.push(x);
    }
    assert_eq!(squares, [0, 8, 16, 24, 32]);
    // 10 frames a second, and the last one (the verdict) held longer.
    assert_eq!(&delays[..4], [10; 4]);
    assert!(delays[4] > 100, "{delays:?}");
}

#[test]
fn frames_go_to_numbered_pngs() {
    let dir = tempdir().join("frames");
    let mut writer = VideoWriter::create(&dir, 64, 48, 10).unwrap();
    writer.push(&frame(0)).unwrap();
    writer.push(&frame(8)).unwrap();
    writer.finish().unwrap();
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["frame_00001.png", "frame_00002.png"]);
}

/// Set (to anything) where ffmpeg must be installed, as in CI: the MP4 test then has to write
/// a real video instead of checking the error that says ffmpeg is missing.
const REQUIRE_FFMPEG: &str = "COVERWRIGHT_REQUIRE_FFMPEG";

#[test]
fn mp4_is_written_through_ffmpeg_or_says_it_needs_it() {
    let out = tempdir().join("test.mp4");
    let has_ffmpeg = std::process::Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok();
    assert!(
        has_ffmpeg || std::env::var_os(REQUIRE_FFMPEG).is_none(),
        "{REQUIRE_FFMPEG} is set, and ffmpeg is not installed"
    );
    // An odd side too (a window's view can be any size): H.264 keeps the even part.
    match VideoWriter::create(&out, 63, 47, 10) {
        Ok(mut writer) => {
            assert!(has_ffmpeg);
            for at in [0, 20, 40] {
                writer.push(&frame(at).crop([0, 0, 63, 47])).unwrap();
            }
            writer.finish().unwrap();
            // Read back by ffprobe: three frames of 62 x 46 at 10 a second.
            let probe = std::process::Command::new("ffprobe")
                .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
                .args([
                    "-show_entries",
                    "stream=width,height,r_frame_rate,nb_read_frames",
                ])
                .args(["-of", "csv=p=0"])
                .arg(&out)
                .output()
                .expect("ffprobe comes with ffmpeg");
            let probe = String::from_utf8_lossy(&probe.stdout);
            assert_eq!(probe.trim(), "62,46,10/1,3", "ffprobe reads {probe:?}");
        }
        Err(e) => {
            assert!(!has_ffmpeg, "{e}");
            assert!(matches!(e, VideoError::NoFfmpeg(_)));
            assert!(e.to_string().contains("ffmpeg"), "{e}");
            assert!(!out.exists(), "nothing is written without ffmpeg");
        }
    }
}

#[test]
fn the_overlay_is_drawn_over_a_dark_band() {
    let mut f = frame(40);
    let before = f.clone();
    f.stamp(&["ITERATION 12".into()], 10, [235, 235, 235]);
    let light = f.rgba.chunks(4).filter(|p| p[0] == 235).count();
    assert!(light > 30, "{light} text pixels");
    // Below the band the frame is untouched.
    let row = |f: &Frame, y: usize| f.rgba[4 * 64 * y..4 * 64 * (y + 1)].to_vec();
    assert_eq!(row(&f, 40), row(&before, 40));
}

fn tempdir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "coverwright-video-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
