//! PNG encoding of an RGB pixel buffer.

use std::path::Path;

use crate::ReportError;

/// Encodes an 8-bit RGB buffer of `width x height` pixels (row-major, 3 bytes
/// per pixel) as PNG bytes. `path` names the file in errors only.
///
/// # Errors
/// [`ReportError::PngEncode`] if the encoder fails (e.g. wrong buffer size).
pub fn encode_png_rgb(rgb: &[u8], width: u32, height: u32, path: &Path) -> Result<Vec<u8>, ReportError> {
    let mut out = Vec::new();
    let e = |source| ReportError::PngEncode { path: path.to_path_buf(), source };
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut w = enc.write_header().map_err(e)?;
        w.write_image_data(rgb).map_err(e)?;
        w.finish().map_err(e)?;
    }
    Ok(out)
}
