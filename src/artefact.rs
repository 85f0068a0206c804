//! Measured images, kept beside `measurements.json` as OpenEXR files.
//!
//! An image in the measurements serialises as its name, size and a
//! fingerprint of its pixels; the pixels go to `<name>.exr` in the report
//! folder (32-bit float RGB, lossless ZIP: they read back to the same bits).
//! The runner says which folder: [`writing_to`] while measurements are
//! saved, [`reading_from`] while they are read back, so `metro report`
//! re-draws the same pixels. Outside both, an image serialises without
//! touching a file (what reproducibility checks compare: the fingerprint).

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use serde::de::Error as _;
use serde::ser::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::render::{Film, Filter, Vec3};

/// A linear RGB image, row-major from the top-left.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// File stem in the report folder: unique within a run.
    pub name: String,
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<[f32; 3]>,
}

impl Image {
    /// The film rounded to f32, as it will be saved and drawn.
    pub fn from_film(name: impl Into<String>, film: &Film) -> Image {
        Image {
            name: name.into(),
            width: film.width(),
            height: film.height(),
            rgb: film
                .pixels()
                .iter()
                .map(|p| p.to_array().map(|c| c as f32))
                .collect(),
        }
    }

    /// The image as a film for drawing (tone mapping, error maps).
    pub fn to_film(&self, filter: Filter) -> Film {
        let mut film = Film::new(self.width, self.height, filter);
        for (p, q) in film.pixels_mut().iter_mut().zip(&self.rgb) {
            *p = Vec3::from_array(q.map(f64::from));
        }
        film
    }

    fn fingerprint(&self) -> u64 {
        let bytes: Vec<u8> = self
            .rgb
            .iter()
            .flat_map(|p| p.iter().flat_map(|c| c.to_bits().to_le_bytes()))
            .collect();
        crate::rng::fnv1a(&bytes)
    }

    fn file(&self, dir: &Path) -> PathBuf {
        dir.join(format!("{}.exr", self.name))
    }
}

#[derive(Clone)]
enum Mode {
    Off,
    Write(PathBuf),
    Read(PathBuf),
}

thread_local! {
    static MODE: RefCell<Mode> = const { RefCell::new(Mode::Off) };
}

fn with_mode<T>(mode: Mode, f: impl FnOnce() -> T) -> T {
    let before = MODE.with(|m| m.replace(mode));
    let out = f();
    MODE.with(|m| *m.borrow_mut() = before);
    out
}

/// Run `f` (a serialisation) with images written into `dir`.
pub fn writing_to<T>(dir: &Path, f: impl FnOnce() -> T) -> T {
    with_mode(Mode::Write(dir.to_path_buf()), f)
}

/// Run `f` (a deserialisation) with images read from `dir`.
pub fn reading_from<T>(dir: &Path, f: impl FnOnce() -> T) -> T {
    with_mode(Mode::Read(dir.to_path_buf()), f)
}

#[derive(Serialize, Deserialize)]
struct Header {
    name: String,
    width: usize,
    height: usize,
    /// FNV-1a of the pixels' bits, hex.
    pixels: String,
}

impl Serialize for Image {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if let Mode::Write(dir) = MODE.with(|m| m.borrow().clone()) {
            write_exr(self, &self.file(&dir)).map_err(S::Error::custom)?;
        }
        Header {
            name: self.name.clone(),
            width: self.width,
            height: self.height,
            pixels: format!("{:016x}", self.fingerprint()),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Image {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let h = Header::deserialize(d)?;
        let Mode::Read(dir) = MODE.with(|m| m.borrow().clone()) else {
            return Err(D::Error::custom(format!(
                "image {} can only be read beside its measurements.json",
                h.name
            )));
        };
        let path = dir.join(format!("{}.exr", h.name));
        let rgb = read_exr(&path, h.width, h.height).map_err(D::Error::custom)?;
        let image = Image {
            name: h.name,
            width: h.width,
            height: h.height,
            rgb,
        };
        if format!("{:016x}", image.fingerprint()) != h.pixels {
            return Err(D::Error::custom(format!(
                "{} does not hold the pixels measurements.json names",
                path.display()
            )));
        }
        Ok(image)
    }
}

fn write_exr(img: &Image, path: &Path) -> Result<(), String> {
    use exr::prelude::*;
    let w = img.width;
    let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
        let [r, g, b] = img.rgb[p.y() * w + p.x()];
        (r, g, b)
    });
    let layer = Layer::new(
        (img.width, img.height),
        LayerAttributes::named("rgb"),
        Encoding::SMALL_LOSSLESS,
        channels,
    );
    exr::prelude::Image::from_layer(layer)
        .write()
        .to_file(path)
        .map_err(|e| format!("writing {}: {e}", path.display()))
}

fn read_exr(path: &Path, width: usize, height: usize) -> Result<Vec<[f32; 3]>, String> {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgb_channels(
            |res, _| (res.width(), vec![[0f32; 3]; res.width() * res.height()]),
            |(w, px): &mut (usize, Vec<[f32; 3]>), p, (r, g, b): (f32, f32, f32)| {
                px[p.y() * *w + p.x()] = [r, g, b];
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| format!("reading {}: {e}", path.display()))?;
    let layer = image.layer_data;
    let size = layer.size;
    if (size.width(), size.height()) != (width, height) {
        return Err(format!(
            "{} is {}×{}, measurements.json says {width}×{height}",
            path.display(),
            size.width(),
            size.height()
        ));
    }
    Ok(layer.channel_data.pixels.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_round_trip_through_their_exr_exactly() {
        let dir = std::env::temp_dir().join(format!("metro-artefact-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut film = Film::new(7, 3, Filter::Box);
        for (i, p) in film.pixels_mut().iter_mut().enumerate() {
            *p = Vec3::new(i as f64 * 0.1, 1e-30 * i as f64, 1e30 / (1.0 + i as f64));
        }
        let img = Image::from_film("test", &film);
        let text = writing_to(&dir, || serde_json::to_string(&img)).unwrap();
        assert!(dir.join("test.exr").exists());
        let back: Image = reading_from(&dir, || serde_json::from_str(&text)).unwrap();
        assert_eq!(back, img);
        // Without a folder nothing is written, and reading is refused.
        assert_eq!(serde_json::to_string(&img).unwrap(), text);
        assert!(serde_json::from_str::<Image>(&text).is_err());
        // A changed file is caught by the fingerprint.
        let mut other = img.clone();
        other.rgb[0][0] = 5.0;
        writing_to(&dir, || serde_json::to_string(&other)).unwrap();
        assert!(reading_from(&dir, || serde_json::from_str::<Image>(&text)).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
