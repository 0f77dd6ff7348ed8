//! Rendering figures in memory and writing them atomically to files.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use image::ImageEncoder;
use plotters::prelude::*;

use super::{DrawError, Figure, Format, Output, PlotError};

/// Renders `figure` into an RGB8 buffer (`width * height * 3` bytes, row
/// major), e.g. for tests or embedding.
pub fn render_rgb<F: Figure + ?Sized>(figure: &F, size: (u32, u32)) -> Result<Vec<u8>, DrawError> {
    check_size(size)?;
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        figure.draw(&root)?;
        root.present()?;
    }
    Ok(buf)
}

/// Renders `figure` as an SVG document.
pub fn render_svg<F: Figure + ?Sized>(figure: &F, size: (u32, u32)) -> Result<String, DrawError> {
    check_size(size)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        figure.draw(&root)?;
        root.present()?;
    }
    Ok(svg)
}

fn check_size(size: (u32, u32)) -> Result<(), DrawError> {
    if size.0 < 50 || size.1 < 50 || size.0 > 20_000 || size.1 > 20_000 {
        return Err(DrawError::InvalidInput(format!(
            "image size {}x{} outside 50..=20000 px",
            size.0, size.1
        )));
    }
    Ok(())
}

/// Writes `figure` in every format of `out` and returns the paths written.
///
/// All formats are rendered in memory before any file is touched; each file
/// is then written to `<file>.tmp` and renamed over `<file>`. Missing parent
/// directories are created.
pub fn save<F: Figure + ?Sized>(
    figure: &F,
    out: impl Into<Output>,
) -> Result<Vec<PathBuf>, PlotError> {
    let out = out.into();
    if out.formats.is_empty() {
        return Err(PlotError::NoFormats { path: out.stem });
    }
    let mut rendered = Vec::with_capacity(out.formats.len());
    for &format in &out.formats {
        let path = out.path_for(format);
        let bytes = match format {
            Format::Png => {
                let rgb = render_rgb(figure, out.size).map_err(|e| e.at(&path))?;
                encode_png(&rgb, out.size).map_err(|message| PlotError::Encode {
                    path: path.clone(),
                    message,
                })?
            }
            Format::Svg => render_svg(figure, out.size)
                .map_err(|e| e.at(&path))?
                .into_bytes(),
        };
        rendered.push((path, bytes));
    }
    let mut written = Vec::with_capacity(rendered.len());
    for (path, bytes) in rendered {
        write_atomic(&path, &bytes)?;
        written.push(path);
    }
    Ok(written)
}

fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, String> {
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    Ok(png)
}

/// Writes `bytes` to `<path>.tmp`, syncs it and renames it to `path`.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| PlotError::Io { path: p, source }
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        fs::create_dir_all(parent).map_err(io(parent))?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })()
    .map_err(io(&tmp))
    .and_then(|()| fs::rename(&tmp, path).map_err(io(path)));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
