//! The pattern as DXF, for cutters and CAD programs: every line of [`Pattern::marks`] as a
//! lightweight polyline in millimetres (the header says so: `$INSUNITS` millimetres,
//! `$MEASUREMENT` metric), y up as on the sheet, on a layer by what it is, so a cutter can cut
//! `CUT`, mark `NOTCH` and `GRAIN` and draw or skip the rest. Lettering is polylines too (no fonts).

use super::{Ink, Pattern};
use dxf::entities::{Entity, EntityType, LwPolyline};
use dxf::enums::{AcadVersion, DrawingUnits, Units};
use dxf::tables::Layer;
use dxf::{Color, Drawing, LwPolylineVertex};

/// The layer of each kind of line, and its colour (AutoCAD colour index).
pub const LAYERS: [(Ink, &str, u8); 6] = [
    (Ink::Cut, "CUT", 7),
    (Ink::Seam, "STITCH", 8),
    (Ink::Hem, "HEM", 5),
    (Ink::Notch, "NOTCH", 1),
    (Ink::Lettering, "TEXT", 3),
    (Ink::Grain, "GRAIN", 6),
];

/// The layer a line of `ink` goes on.
pub fn layer_of(ink: Ink) -> &'static str {
    LAYERS
        .iter()
        .find(|(i, _, _)| *i == ink)
        .map_or("0", |(_, name, _)| name)
}

/// Writes `pattern` as an ASCII DXF (AutoCAD 2000).
pub fn to_dxf(pattern: &Pattern) -> Result<Vec<u8>, String> {
    let mut drawing = Drawing::new();
    drawing.header.version = AcadVersion::R2000;
    drawing.header.default_drawing_units = Units::Millimeters;
    drawing.header.drawing_units = DrawingUnits::Metric;
    for (_, name, colour) in LAYERS {
        drawing.add_layer(Layer {
            name: name.to_string(),
            color: Color::from_index(colour),
            ..Default::default()
        });
    }
    for mark in pattern.marks() {
        let mut line = LwPolyline {
            vertices: mark
                .points
                .iter()
                .map(|p| LwPolylineVertex {
                    x: p.x,
                    y: p.y,
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        };
        line.set_is_closed(mark.closed);
        let mut entity = Entity::new(EntityType::LwPolyline(line));
        entity.common.layer = layer_of(mark.ink).to_string();
        drawing.add_entity(entity);
    }
    let mut bytes = Vec::new();
    drawing
        .save(&mut bytes)
        .map_err(|e| format!("cannot write the DXF: {e}"))?;
    Ok(bytes)
}
