//! All drawing of the binary: SVG line charts ([`plot`]), the panels of the paper's
//! figures ([`paper`]), regime charts ([`chart`]), basin maps ([`basins`]) and Floquet maps ([`floquet_map`]).
//!
//! Every picture is a [`Drawing`]: drawn once by generic code on any plotters backend,
//! written as SVG, or as PNG (plotters' `BitMapBackend`) when the path ends in `.png`,
//! or both with `--png`. Text is laid out and rasterised with one built-in font
//! (`assets/DejaVuSans-subset.ttf`, see `assets/FONT-LICENSE`), so a picture has the same
//! layout on every machine and a PNG needs no system font.

pub(crate) mod basins;
pub(crate) mod cascade;
pub(crate) mod chart;
pub(crate) mod floquet_map;
pub(crate) mod grid;
pub(crate) mod labels;
pub(crate) mod paper;
pub(crate) mod plot;

use crate::error::{CliError, CliResult};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

/// The built-in font (a subset of DejaVu Sans: ASCII, Latin-1, Greek, a few symbols).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans-subset.ttf");

/// Register the built-in font as `sans-serif` (once): every picture's text uses it.
pub(crate) fn fonts() -> CliResult<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(CliError::Draw("the built-in font could not be read".into()))
    }
}

/// The colours of curve families (the first six) and of basins (all ten).
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(255, 187, 120),
];

/// A drawing-backend failure as the CLI's error.
pub(crate) fn draw_err(e: &dyn std::fmt::Display) -> CliError {
    CliError::Draw(e.to_string())
}

/// A picture that can be drawn on any plotters backend.
pub(crate) trait Drawing {
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32);
    /// Draw the whole picture on `root` (already filled white).
    ///
    /// # Errors
    /// A drawing failure of the backend.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> CliResult<()>;
}

/// The picture as SVG text.
///
/// # Errors
/// A drawing failure.
pub(crate) fn svg(d: &impl Drawing) -> CliResult<String> {
    fonts()?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, d.size()).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        d.draw(&root)?;
        root.present().map_err(|e| draw_err(&e))?;
    }
    Ok(out)
}

/// The picture as a PNG file's bytes (8-bit RGB).
///
/// # Errors
/// A drawing or encoding failure.
pub(crate) fn png(d: &impl Drawing) -> CliResult<Vec<u8>> {
    fonts()?;
    let (w, h) = d.size();
    let mut pixels = vec![255u8; 3 * w as usize * h as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        d.draw(&root)?;
        root.present().map_err(|e| draw_err(&e))?;
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        // line art on white: unfiltered rows at the best deflate level are about a
        // tenth of the default's size (a 900 x 536 cascade: 39 KB instead of 367 KB)
        enc.set_compression(png::Compression::Best);
        enc.set_filter(png::FilterType::NoFilter);
        let encode = |e: png::EncodingError| CliError::Draw(format!("encoding the PNG: {e}"));
        let mut writer = enc.write_header().map_err(encode)?;
        writer.write_image_data(&pixels).map_err(encode)?;
        writer.finish().map_err(encode)?;
    }
    Ok(bytes)
}

/// Whether `path` names a PNG file (its extension is `png`, any case).
pub(crate) fn is_png(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// The PNG written beside an SVG path with `--png`.
pub(crate) fn png_beside(path: &Path) -> PathBuf {
    path.with_extension("png")
}

/// The checks of `--png` before any work: it needs `--svg FILE` (the PNG goes beside
/// it), and the PNG's path must be a valid output like the SVG's.
///
/// # Errors
/// [`CliError::BadInput`] naming `--png`.
pub(crate) fn check_png(
    svg: Option<&Path>,
    png: bool,
    out: Option<&Path>,
    inputs: &[&Path],
) -> CliResult<()> {
    match (svg, png) {
        (None, true) => Err(CliError::BadInput(
            "--png writes a PNG beside the --svg picture: give --svg FILE too (or --svg FILE.png for the PNG alone)"
                .into(),
        )),
        (Some(path), true) if !is_png(path) => {
            crate::output::check_svg(&png_beside(path), out, inputs).map_err(|e| match e {
                CliError::BadInput(m) => CliError::BadInput(format!("--png: {m}")),
                other => other,
            })
        }
        _ => Ok(()),
    }
}

/// The checks of `--svg FILE` and `--png` before any work ([`check_png`]).
///
/// # Errors
/// [`CliError::BadInput`] naming the flag.
pub(crate) fn check_picture(
    svg: Option<&Path>,
    png: bool,
    out: Option<&Path>,
    inputs: &[&Path],
) -> CliResult<()> {
    if let Some(path) = svg {
        crate::output::check_svg(path, out, inputs)?;
    }
    check_png(svg, png, out, inputs)
}

/// Whether `geardyn paper --png` asked for a PNG beside each SVG (set once by the
/// command before it writes its figures).
static PAPER_PNG: AtomicBool = AtomicBool::new(false);

/// Ask for a PNG beside every SVG that [`write_beside`] writes.
pub(crate) fn set_png_beside(on: bool) {
    PAPER_PNG.store(on, Ordering::Relaxed);
}

/// Write `d` to `path`: PNG when the path ends in `.png`, else SVG, and with `png` also
/// a PNG beside the SVG (same name, `.png`).
///
/// # Errors
/// A drawing or write failure, as [`CliError::Picture`].
pub(crate) fn write(d: &impl Drawing, path: &Path, png_too: bool) -> CliResult<()> {
    let wrap = |e: CliError| CliError::Picture(Box::new(e));
    if is_png(path) {
        return crate::output::write_atomic(path, &png(d)?).map_err(wrap);
    }
    crate::output::write_picture(path, &svg(d)?)?;
    if png_too {
        crate::output::write_atomic(&png_beside(path), &png(d)?).map_err(wrap)?;
    }
    Ok(())
}

/// [`write`] with the PNG beside the SVG when [`set_png_beside`] asked for it.
///
/// # Errors
/// As [`write`].
pub(crate) fn write_beside(d: &impl Drawing, path: &Path) -> CliResult<()> {
    write(d, path, PAPER_PNG.load(Ordering::Relaxed))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A red square on white with a label.
    struct Square;

    impl Drawing for Square {
        fn size(&self) -> (u32, u32) {
            (40, 30)
        }
        fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> CliResult<()> {
            root.draw(&Rectangle::new([(10, 10), (20, 20)], RED.filled()))
                .map_err(|e| draw_err(&e))?;
            root.draw(&Text::new("µm", (22, 2), ("sans-serif", 12).into_font()))
                .map_err(|e| draw_err(&e))
        }
    }

    #[test]
    fn png_has_the_pixels_drawn() {
        let bytes = png(&Square).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (40, 30));
        let px = |x: usize, y: usize| &buf[3 * (y * 40 + x)..3 * (y * 40 + x) + 3];
        assert_eq!(px(15, 15), &[255, 0, 0]); // inside the square
        assert_eq!(px(5, 25), &[255, 255, 255]); // background
                                                 // the text put dark pixels right of the square, where nothing else is drawn
        let dark = (22..40)
            .flat_map(|x| (0..14).map(move |y| (x, y)))
            .filter(|&(x, y)| px(x, y)[0] < 128)
            .count();
        assert!(dark > 5, "{dark} dark pixels of text");
        assert!(svg(&Square).unwrap().contains("µm"));
    }

    #[test]
    fn the_extension_chooses_the_format() {
        assert!(is_png(Path::new("a/b.PNG")) && !is_png(Path::new("a.svg")));
        assert_eq!(png_beside(Path::new("x/map.svg")), Path::new("x/map.png"));
    }
}
