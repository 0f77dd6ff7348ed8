//! Where a figure goes: its formats, path stem and pixel size.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use super::DEFAULT_SIZE;

/// Output file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// 8-bit RGB PNG, text rasterised from the embedded font.
    Png,
    /// SVG with real `<text>` elements.
    Svg,
}

impl Format {
    /// File extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
        }
    }
}

/// Where and how to write a figure: a path stem (the extension is appended,
/// so `out/gain` or `out/gain.v2` both keep their name), the formats and the
/// pixel size. Converts from any path-like value with both formats and
/// [`DEFAULT_SIZE`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Output {
    /// Path without extension.
    pub stem: PathBuf,
    /// Formats to write, in order.
    pub formats: Vec<Format>,
    /// Image size in pixels (width, height); also the SVG canvas size.
    pub size: (u32, u32),
}

impl Output {
    /// PNG and SVG at [`DEFAULT_SIZE`].
    pub fn new(stem: impl Into<PathBuf>) -> Self {
        Output {
            stem: stem.into(),
            formats: vec![Format::Png, Format::Svg],
            size: DEFAULT_SIZE,
        }
    }

    /// Replaces the format list.
    pub fn formats(mut self, formats: &[Format]) -> Self {
        self.formats = formats.to_vec();
        self
    }

    /// Replaces the pixel size.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = (width, height);
        self
    }

    /// The file written for `format`: the stem with `.png` / `.svg` appended.
    pub fn path_for(&self, format: Format) -> PathBuf {
        let mut s: OsString = self.stem.clone().into_os_string();
        s.push(".");
        s.push(format.extension());
        PathBuf::from(s)
    }
}

macro_rules! output_from {
    ($($t:ty),*) => {$(
        impl From<$t> for Output {
            fn from(stem: $t) -> Self {
                Output::new(stem)
            }
        }
    )*};
}
output_from!(&str, String, &String, &Path, PathBuf, &PathBuf);
