//! `--plot FILE.svg|png` as a user runs it: the files are valid images with the table's curves
//! and labelled axes in them, and bad requests are refused before any work.

use std::path::PathBuf;
use std::process::{Command, Output};

fn vengine(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vengine"))
        .args(args)
        .output()
        .expect("the vengine binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("plots");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_file(&path);
    path
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The PNG decodes, has the announced size, and is not blank: a sizeable share of inked
/// pixels and the first palette colours (one per curve) present.
fn check_png(path: &PathBuf, width: u32, height: u32, curves: usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().expect("a valid PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("a decodable PNG frame");
    assert_eq!((info.width, info.height), (width, height));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let pixels: Vec<[u8; 3]> = buf[..info.buffer_size()]
        .chunks(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let inked = pixels.iter().filter(|p| **p != [255, 255, 255]).count();
    let share = inked as f64 / pixels.len() as f64;
    assert!(share > 0.01 && share < 0.6, "inked share {share}");
    // the palette's first colours, one per curve (31,119,180), (214,39,40), (44,160,44), …
    let palette = [
        [31, 119, 180],
        [214, 39, 40],
        [44, 160, 44],
        [255, 127, 14],
        [148, 103, 189],
    ];
    for colour in &palette[..curves.min(palette.len())] {
        let count = pixels.iter().filter(|p| *p == colour).count();
        assert!(
            count > 200,
            "curve colour {colour:?} drawn on only {count} pixels"
        );
    }
}

#[test]
fn kinematics_png_has_five_panels_of_curves() {
    let path = scratch("kinematics.png");
    let o = vengine(&[
        "kinematics",
        "--rpm",
        "3000",
        "--plot",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).lines().count(),
        721,
        "the CSV is still written"
    );
    check_png(&path, 1000, 40 + 300 * 5, 1);
}

/// Counts `<polyline>` elements and the points of each, and collects the text, of an SVG.
fn read_svg(path: &PathBuf) -> (Vec<usize>, String) {
    use quick_xml::events::Event;
    let text = std::fs::read_to_string(path).unwrap();
    let mut reader = quick_xml::Reader::from_str(&text);
    let mut lines = Vec::new();
    let mut labels = String::new();
    let mut saw_svg = false;
    loop {
        match reader.read_event().expect("well-formed SVG") {
            Event::Start(e) | Event::Empty(e) => {
                let name = e.name();
                if name.as_ref() == b"svg" {
                    saw_svg = true;
                }
                if name.as_ref() == b"polyline" {
                    let points = e
                        .attributes()
                        .filter_map(Result::ok)
                        .find(|a| a.key.as_ref() == b"points")
                        .map(|a| String::from_utf8_lossy(&a.value).split_whitespace().count())
                        .unwrap_or(0);
                    lines.push(points);
                }
            }
            Event::Text(t) => {
                labels.push_str(&String::from_utf8_lossy(&t));
                labels.push('\n');
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert!(saw_svg, "an <svg> root");
    (lines, labels)
}

#[test]
fn torque_svg_draws_every_cylinder_and_the_total_at_every_row() {
    let path = scratch("torque.svg");
    let o = vengine(&[
        "torque",
        "--rpm",
        "6000",
        "--step-deg",
        "2",
        "--plot",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (lines, labels) = read_svg(&path);
    // 4 cylinders + total, 360 rows each (legend swatches are 2-point lines)
    let curves = lines.iter().filter(|&&n| n == 360).count();
    assert_eq!(curves, 5, "polylines and their point counts: {lines:?}");
    for label in [
        "inertia torque (N·m)",
        "engine angle θ (°)",
        "cyl1_nm",
        "cyl4_nm",
        "total_nm",
    ] {
        assert!(
            labels.contains(label),
            "label {label:?} missing from {labels}"
        );
    }
}

#[test]
fn every_table_command_plots() {
    let cam = "examples/cams/measured-lobe.txt";
    let cases: Vec<Vec<&str>> = vec![
        vec!["throttle"],
        vec![
            "valve-area",
            "--engine",
            "examples/engines/appendix-a.toml",
            "--valve",
            "intake",
        ],
        vec!["otto", "--sweep"],
        vec!["otto", "--pv"],
        vec!["cam", "solve", "--profile", cam],
        vec!["torque", "--map", "--rpm-list", "1000,3000", "--wide"],
    ];
    for (k, args) in cases.into_iter().enumerate() {
        let path = scratch(&format!("table-{k}.svg"));
        let mut all = args.clone();
        all.extend(["--plot", path.to_str().unwrap()]);
        let o = vengine(&all);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let (lines, _) = read_svg(&path);
        assert!(
            lines.iter().any(|&n| n > 20),
            "{args:?}: no curve in {lines:?}"
        );
    }
}

/// `map --plot` draws a curve a throttle angle, each through every speed, in a panel a
/// quantity (the knock integral's with --octane), from the rows it writes.
#[test]
fn map_svg_draws_a_curve_a_throttle_angle_through_every_speed() {
    let path = scratch("map.svg");
    let o = vengine(&[
        "map",
        "--rpm-list",
        "2000,1000,3000",
        "--throttle-list",
        "10,86",
        "--octane",
        "95",
        "--cycles",
        "3",
        "--steps-per-cycle",
        "360",
        "--plot",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (lines, labels) = read_svg(&path);
    // 7 panels × 2 throttle angles, 3 speeds each (legend swatches are 2-point lines)
    let curves = lines.iter().filter(|&&n| n == 3).count();
    assert_eq!(curves, 14, "polylines and their point counts: {lines:?}");
    for label in [
        "torque (N·m)",
        "manifold pressure (kPa)",
        "knock integral (–)",
        "engine speed (rev/min)",
        "torque_nm at 10°",
        "sfc_g_kwh at 86°",
    ] {
        assert!(
            labels.contains(label),
            "label {label:?} missing from {labels}"
        );
    }
}

#[test]
fn bad_plot_requests_are_refused_in_one_line() {
    let jpg = scratch("k.jpg");
    let directory_svg = scratch("a-directory.svg");
    std::fs::create_dir_all(&directory_svg).unwrap();
    for (args, needle) in [
        (
            vec![
                "kinematics",
                "--rpm",
                "3000",
                "--plot",
                jpg.to_str().unwrap(),
            ],
            ".svg or .png",
        ),
        (vec!["otto", "--plot", "x.svg"], "--sweep"),
        (
            vec!["torque", "--rpm", "3000", "--orders", "--plot", "x.svg"],
            "--orders",
        ),
        (
            vec!["torque", "--map", "--rpm-list", "1000", "--plot", "x.svg"],
            "--wide",
        ),
        (
            vec![
                "kinematics",
                "--rpm",
                "3000",
                "--plot",
                "/nonexistent/dir/k.svg",
            ],
            "no directory /nonexistent/dir to write it in",
        ),
        // the commands that run long check it first too (their code; the run takes seconds)
        (
            vec![
                "transient",
                "--fit",
                "docs/map/mean-value.toml",
                "--plot",
                "/nonexistent/dir/t.svg",
            ],
            "no directory /nonexistent/dir",
        ),
        (
            vec!["cycle", "--plot", "/nonexistent/dir/c.svg"],
            "no directory /nonexistent/dir",
        ),
        // a plot that cannot be written for another reason (the name is a directory's):
        // refused after the work, and no table written either
        (
            vec!["throttle", "--plot", directory_svg.to_str().unwrap()],
            "cannot draw",
        ),
        (
            vec!["map", "--rpm-list", "1000", "--plot", jpg.to_str().unwrap()],
            ".svg or .png",
        ),
        (
            vec!["map", "--spark-list", "10,20", "--plot", "x.svg"],
            "--spark-list",
        ),
    ] {
        let o = vengine(&args);
        assert!(!o.status.success(), "{args:?} succeeded");
        let e = stderr(&o);
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
        assert!(o.stdout.is_empty(), "{args:?}: a table written on error");
    }
    assert!(!jpg.exists());
}
