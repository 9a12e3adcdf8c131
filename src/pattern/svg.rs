//! The pattern as SVG at true scale: the document's width and height are given in
//! millimetres and one user unit is one millimetre, so it prints at size. Each piece is a
//! group with its cut line (solid), its stitch line (dashed along seams, dash-dotted along
//! hems), its notches, its numbers and labels drawn as paths, and its grain line (class
//! `grain`). A 50 mm square above the pieces checks the print's scale; the title block
//! (class `title`) is under it.

use super::font::strokes;
use super::{EdgeKind, LabelKind, Pattern, grain_arrow, lettering_width, run_points};
use glam::DVec2;
use std::fmt::Write;

/// The SVG document of `pattern`.
pub fn to_svg(pattern: &Pattern) -> String {
    let DVec2 {
        x: width,
        y: height,
    } = pattern.drawing_size();
    // Sheet coordinates have y up; SVG's go down.
    let at = |p: DVec2| DVec2::new(p.x, height - p.y);
    let mut svg = String::new();
    let _ = writeln!(svg, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.3}mm" height="{height:.3}mm" viewBox="0 0 {width:.3} {height:.3}">"#
    );
    let _ = writeln!(svg, "<title>Coverwright pattern</title>");
    let _ = writeln!(
        svg,
        r#"<rect class="sheet" x="0" y="0" width="{width:.3}" height="{height:.3}" fill="white" stroke="silver" stroke-width="0.3"/>"#
    );
    for piece in &pattern.pieces {
        let _ = writeln!(
            svg,
            r#"<g class="piece" id="piece-{}" data-patch="{}">"#,
            piece.patch.0 + 1,
            piece.patch.0
        );
        let _ = writeln!(
            svg,
            r#"<path class="cut" d="{}" fill="none" stroke="black" stroke-width="0.4"/>"#,
            path(piece.cut.iter().copied().map(at), true)
        );
        for run in &piece.runs {
            let (kind, seam, style) = match run.kind {
                EdgeKind::Seam(id) => (
                    "seam",
                    Some(id),
                    r#"stroke="dimgray" stroke-dasharray="3 1.5""#,
                ),
                EdgeKind::Hem => (
                    "hem",
                    None,
                    r#"stroke="royalblue" stroke-dasharray="6 1.5 1 1.5""#,
                ),
            };
            let seam = seam.map_or(String::new(), |id| format!(r#" data-seam="{}""#, id.0));
            let _ = writeln!(
                svg,
                r#"<path class="stitch" data-kind="{kind}"{seam} d="{}" fill="none" {style} stroke-width="0.3"/>"#,
                path(run_points(&piece.stitch, run).map(at), false)
            );
        }
        for notch in &piece.notches {
            let _ = writeln!(
                svg,
                r#"<path class="notch" data-seam="{}" d="{}" stroke="black" stroke-width="0.4"/>"#,
                notch.seam.0,
                path(notch.segment().map(at), false)
            );
        }
        for label in &piece.labels {
            let class = match label.kind {
                LabelKind::SeamNumber => "seam-number",
                LabelKind::Hem => "hem-mark",
                LabelKind::PieceNumber => "piece-number",
                LabelKind::PieceText => "piece-label",
            };
            let seam = label
                .seam
                .map_or(String::new(), |id| format!(r#" data-seam="{}""#, id.0));
            let _ = write!(
                svg,
                r#"<g class="{class}" data-text="{}"{seam} fill="none" stroke="black" stroke-width="{:.2}">"#,
                label.text,
                lettering_width(label.height)
            );
            for line in strokes(&label.text, label.at, label.height) {
                let _ = write!(
                    svg,
                    r#"<path d="{}"/>"#,
                    path(line.into_iter().map(at), false)
                );
            }
            let _ = writeln!(svg, "</g>");
        }
        let _ = write!(
            svg,
            r#"<g class="grain" fill="none" stroke="black" stroke-width="0.4">"#
        );
        for line in grain_arrow(piece.grain_line) {
            let _ = write!(
                svg,
                r#"<path d="{}"/>"#,
                path(line.into_iter().map(at), false)
            );
        }
        let _ = writeln!(svg, "</g>");
        let _ = writeln!(svg, "</g>");
    }
    calibration(&mut svg, pattern, at);
    for (line, centre, height) in pattern.title_lettering() {
        let _ = write!(
            svg,
            r#"<g class="title" data-text="{line}" fill="none" stroke="black" stroke-width="{:.2}">"#,
            lettering_width(height)
        );
        for stroke in strokes(line, centre, height) {
            let _ = write!(
                svg,
                r#"<path d="{}"/>"#,
                path(stroke.into_iter().map(at), false)
            );
        }
        let _ = writeln!(svg, "</g>");
    }
    let _ = writeln!(svg, "</svg>");
    svg
}

/// The 50 mm calibration square and its label, in the strip above the pieces.
fn calibration(svg: &mut String, pattern: &Pattern, at: impl Fn(DVec2) -> DVec2) {
    let _ = writeln!(
        svg,
        r#"<path class="calibration" d="{}" fill="none" stroke="black" stroke-width="0.3"/>"#,
        path(pattern.calibration_square().map(&at), true)
    );
    let _ = write!(
        svg,
        r#"<g class="calibration-label" fill="none" stroke="black" stroke-width="0.3">"#
    );
    let (centre, height) = pattern.calibration_label();
    for line in strokes("50 MM", centre, height) {
        let _ = write!(
            svg,
            r#"<path d="{}"/>"#,
            path(line.into_iter().map(&at), false)
        );
    }
    let _ = writeln!(svg, "</g>");
}

/// Path data through `points`, closed if `closed`.
fn path(points: impl IntoIterator<Item = DVec2>, closed: bool) -> String {
    let mut d = String::new();
    for (i, p) in points.into_iter().enumerate() {
        let _ = write!(
            d,
            "{}{:.3} {:.3} ",
            if i == 0 { "M" } else { "L" },
            p.x,
            p.y
        );
    }
    if closed {
        d.push('Z');
    }
    d.trim_end().to_string()
}
