//! Figures of a [`Map3d`], drawn with plotters as PNG and SVG ([`SIZE`] pixels, as the 2D
//! plots), with the 2D plots' panel frame, legend and label placer ([`crate::plot::panel`],
//! [`crate::plot::legend`], [`crate::plot::placer`]):
//!
//! - [`contour`]: the plan-view contour plot ([`contour_plot`]: the height map filled by
//!   height, white where unexplored, its contour lines with their heights, the sweep tracks
//!   and the edges over equal-scale axes in mm, with a colour bar);
//! - [`view`]: a 3D view of the surface ([`surface_view`]: the height-map mesh in an oblique
//!   axonometric projection, its cells drawn far to near as quads shaded by height and by a
//!   light (grey where seen from below, through the map's open border) and outlined where the
//!   cells are large enough on the page, with the edges as thick lines on top and the axes'
//!   ticks in mm);
//! - [`edges`]: the edges on either chart, with their dihedral angles.
//!
//! No label covers the data or another label and no legend covers the data: the figures place
//! them (their [`Layout`]s, [`contour_layout`] and [`surface_layout`], say where). plotters
//! draws no shaded 3D meshes, so [`project`] maps world points onto a plain 2D chart: the view
//! turns the world by [`AZIMUTH_DEG`] about z and tilts it by [`ELEVATION_DEG`]. Text uses the
//! bundled font ([`crate::plot::register_font`]); PNG text is rasterised through
//! [`crate::plot::text::TextFix`] and the pixels encoded by [`crate::plot::encode_png`], so
//! both files are byte-identical across runs and machines.

pub mod contour;
pub mod edges;
pub mod view;

pub use contour::contour_panel;
pub use view::{project, surface_panel, toward_viewer};

use crate::error::Result;
use crate::export3d::svg::height_colour;
use crate::map3d::Map3d;
use crate::output::Batch;
use crate::plot::{png_of, svg_and_layouts, Figure, Layout};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Size of the figures \[px\]: width, height (the 2D plots' [`crate::plot::SIZE`]).
pub const SIZE: (u32, u32) = crate::plot::SIZE;

/// The view's turn about +z \[deg\]: world x runs to the right and toward the viewer, y to the
/// right and away.
pub const AZIMUTH_DEG: f64 = -30.0;
/// The view's elevation above the table \[deg\].
pub const ELEVATION_DEG: f64 = 35.0;

const INK: RGBColor = RGBColor(26, 26, 26);
const SWEEP: RGBColor = RGBColor(150, 150, 150);
const FRAME: RGBColor = RGBColor(120, 120, 120);
const UNDERSIDE: RGBColor = RGBColor(190, 190, 190);

/// The plan-view contour plot as (PNG bytes, SVG text) of [`SIZE`].
///
/// # Errors
/// [`crate::Error::Plot`] when plotters or the PNG encoder fails.
pub fn contour_plot(map: &Map3d) -> Result<(Vec<u8>, String)> {
    let title = format!("Contour map: {}", crate::export3d::source_label(map));
    let fig = ContourFigure { title: &title, map };
    Ok((png_of(&fig, SIZE)?, svg_and_layouts(&fig, SIZE)?.0))
}

/// The 3D view of the surface as (PNG bytes, SVG text) of [`SIZE`].
///
/// # Errors
/// [`crate::Error::Plot`] when plotters or the PNG encoder fails.
pub fn surface_view(map: &Map3d) -> Result<(Vec<u8>, String)> {
    let title = format!("Surface: {}", crate::export3d::source_label(map));
    let fig = SurfaceFigure { title: &title, map };
    Ok((png_of(&fig, SIZE)?, svg_and_layouts(&fig, SIZE)?.0))
}

/// What the contour plot ([`contour_plot`]) places, in its pixels.
///
/// # Errors
/// [`crate::Error::Plot`] when plotters fails.
pub fn contour_layout(map: &Map3d) -> Result<Layout> {
    let title = format!("Contour map: {}", crate::export3d::source_label(map));
    Ok(svg_and_layouts(&ContourFigure { title: &title, map }, SIZE)?.1.remove(0))
}

/// What the surface view ([`surface_view`]) places, in its pixels.
///
/// # Errors
/// [`crate::Error::Plot`] when plotters fails.
pub fn surface_layout(map: &Map3d) -> Result<Layout> {
    let title = format!("Surface: {}", crate::export3d::source_label(map));
    Ok(svg_and_layouts(&SurfaceFigure { title: &title, map }, SIZE)?.1.remove(0))
}

/// Writes both figures into `dir`, staged in `batch`, in this order: `<stem>-contours.png`,
/// `<stem>-contours.svg`, `<stem>-surface3d.png`, `<stem>-surface3d.svg`.
///
/// # Errors
/// [`crate::Error::Plot`] when drawing fails, [`crate::Error::Io`] when a file cannot be
/// written.
pub fn stage_plots(batch: &mut Batch, dir: &Path, stem: &str, map: &Map3d) -> Result<()> {
    for (name, (png, svg)) in [("contours", contour_plot(map)?), ("surface3d", surface_view(map)?)] {
        batch.write(&dir.join(format!("{stem}-{name}.png")), &png)?;
        batch.write(&dir.join(format!("{stem}-{name}.svg")), svg.as_bytes())?;
    }
    Ok(())
}

struct ContourFigure<'a> {
    title: &'a str,
    map: &'a Map3d,
}

impl Figure for ContourFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<Vec<Layout>> {
        Ok(vec![contour_panel(area, self.title, self.map)?])
    }
}

struct SurfaceFigure<'a> {
    title: &'a str,
    map: &'a Map3d,
}

impl Figure for SurfaceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<Vec<Layout>> {
        Ok(vec![surface_panel(area, self.title, self.map)?])
    }
}

/// The plotters colour of a height at `t` of the colour range.
fn colour(t: f64) -> RGBColor {
    let [r, g, b] = height_colour(t);
    RGBColor(r, g, b)
}

/// `t` of a height \[m\] in `range` (0.5 when the range is a point).
fn fraction(z: f64, range: (f64, f64)) -> f64 {
    if range.1 > range.0 {
        (z - range.0) / (range.1 - range.0)
    } else {
        0.5
    }
}

/// Whether the height map has a node left unexplored (white in the figures).
fn has_unexplored(map: &Map3d) -> bool {
    let h = &map.heightmap;
    (0..h.ny).any(|j| (0..h.nx).any(|i| crate::export3d::mesh::height(h, i, j).is_none()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export3d::fixture::{box_map, empty_map};

    fn decode(png: &[u8]) -> image::RgbImage {
        image::load_from_memory_with_format(png, image::ImageFormat::Png).expect("PNG decodes").to_rgb8()
    }

    #[test]
    fn both_figures_render_at_their_size_deterministically() {
        let m = box_map();
        for f in [contour_plot, surface_view] {
            let (png, svg) = f(&m).unwrap();
            let img = decode(&png);
            assert_eq!(img.dimensions(), SIZE);
            roxmltree::Document::parse(&svg).expect("well-formed SVG");
            let again = f(&m).unwrap();
            assert_eq!(png, again.0);
            assert_eq!(svg, again.1);
            // The convex edges are drawn in their colour.
            let c = crate::plot::CONVEX;
            assert!(img.pixels().any(|p| p.0 == [c.0, c.1, c.2]));
            let labels: Vec<String> = roxmltree::Document::parse(&svg)
                .unwrap()
                .descendants()
                .filter(|n| n.tag_name().name() == "text")
                .filter_map(|n| n.text().map(|t| t.trim().to_string()))
                .filter(|t| t.ends_with('°'))
                .collect();
            assert_eq!(labels, ["90.0°", "90.5°", "91.0°", "91.5°"]);
        }
    }

    #[test]
    fn the_top_colour_fills_the_contour_plot() {
        let (png, _) = contour_plot(&box_map()).unwrap();
        let img = decode(&png);
        // The top's colour at 60 % over white.
        let top = height_colour(1.0).map(|c| (0.6 * f64::from(c) + 0.4 * 255.0).round() as u8);
        let near = |p: &image::Rgb<u8>| (0..3).all(|k| (i32::from(p.0[k]) - i32::from(top[k])).abs() <= 2);
        assert!(img.pixels().filter(|p| near(p)).count() > 1000);
    }

    #[test]
    fn both_figures_keep_labels_off_the_data_and_say_what_white_is() {
        let m = box_map();
        for l in [contour_layout(&m).unwrap(), surface_layout(&m).unwrap()] {
            assert!(l.overlaps().is_empty(), "{:?}", l.overlaps());
            let angles = l.labels.iter().filter(|x| x.text.ends_with('°')).count();
            assert_eq!(angles, 4, "dropped {:?}", l.dropped);
            assert!(l.legend.is_some());
        }
        for svg in [contour_plot(&m).unwrap().1, surface_view(&m).unwrap().1] {
            assert!(svg.contains("unexplored (white)"));
        }
    }

    #[test]
    fn empty_maps_render_a_note() {
        let m = empty_map();
        for f in [contour_plot, surface_view] {
            let (png, svg) = f(&m).unwrap();
            assert_eq!(decode(&png).dimensions(), SIZE);
            assert!(svg.contains("no surface data in this map"));
        }
    }

    #[test]
    fn the_projection_puts_z_up_and_y_behind() {
        let ((_, v0), d0) = project([0.0, 0.0, 0.0]);
        let ((_, v1), _) = project([0.0, 0.0, 10.0]);
        let (_, d2) = project([0.0, 10.0, 0.0]);
        assert!(v1 > v0);
        assert!(d2 > d0, "a point further along y is further away");
        // x runs to the right.
        assert!(project([10.0, 0.0, 0.0]).0 .0 > 0.0);
        // The viewer is toward decreasing depth, above the table.
        let t = toward_viewer();
        let ((_, _), d3) = project(t);
        assert!(d3 < d0 && t[2] > 0.0);
        assert!((t.iter().map(|c| c * c).sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn stage_plots_writes_four_files() {
        let d = tempfile::tempdir().unwrap();
        let mut b = Batch::new();
        stage_plots(&mut b, d.path(), "stool3d-m3", &box_map()).unwrap();
        let paths = b.commit().unwrap();
        let names: Vec<String> =
            paths.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
        assert_eq!(
            names,
            [
                "stool3d-m3-contours.png",
                "stool3d-m3-contours.svg",
                "stool3d-m3-surface3d.png",
                "stool3d-m3-surface3d.svg"
            ]
        );
    }
}
