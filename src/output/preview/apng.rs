//! Animated previews as APNG: one animation frame per drawn frame, looping
//! forever. Browsers and most image viewers play APNG; viewers that do not
//! show the first frame.

use std::cell::RefCell;
use std::io::{self, Write};
use std::rc::Rc;

use super::{Image, PreviewError, colour_type, samples};

/// An APNG file of `frames` (all the same size) shown at `fps` frames a
/// second, looping forever (greyscale when every frame is grey, else RGB). The first frame is also the still image that
/// viewers without APNG support show. [`ApngEncoder`] does the same a frame
/// at a time.
pub fn encode_apng(frames: &[Image], fps: u16) -> Result<Vec<u8>, PreviewError> {
    let first = frames.first().ok_or(PreviewError::NoFrames)?;
    let mut enc = ApngEncoder::new(first.width, first.height, frames.len(), fps)?;
    for f in frames {
        enc.add(f)?;
    }
    enc.finish()
}

/// Bytes written by a PNG encoder and read back when it is done.
#[derive(Debug, Clone, Default)]
struct Shared(Rc<RefCell<Vec<u8>>>);

impl Write for Shared {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.borrow_mut().extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// One APNG being written: its bytes and the encoder writing them.
struct Stream {
    bytes: Shared,
    writer: png::Writer<Shared>,
}

/// An APNG written a frame at a time, so that only the frame being added is
/// held as pixels, however many frames there are; the bytes are those of
/// [`encode_apng`]. The file is greyscale when every frame is grey: until a
/// frame that is not, a greyscale file is written beside the RGB one, and
/// the one that fits is kept.
pub struct ApngEncoder {
    want: (u32, u32),
    added: usize,
    grey: Option<Stream>,
    rgb: Stream,
}

impl std::fmt::Debug for ApngEncoder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ApngEncoder")
            .field("want", &self.want)
            .field("added", &self.added)
            .field("grey", &self.grey.is_some())
            .finish()
    }
}

fn png_err(e: png::EncodingError) -> PreviewError {
    PreviewError::Png(e.to_string())
}

impl ApngEncoder {
    /// An animation of `count` frames of `width` × `height` pixels at `fps`
    /// frames a second.
    pub fn new(width: u32, height: u32, count: usize, fps: u16) -> Result<Self, PreviewError> {
        if count == 0 {
            return Err(PreviewError::NoFrames);
        }
        let count =
            u32::try_from(count).map_err(|_| PreviewError::Png("too many frames".into()))?;
        let stream = |grey| -> Result<Stream, PreviewError> {
            let bytes = Shared::default();
            let mut enc = png::Encoder::new(bytes.clone(), width, height);
            enc.set_color(colour_type(grey));
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::High);
            enc.set_animated(count, 0).map_err(png_err)?;
            enc.set_frame_delay(1, fps.max(1)).map_err(png_err)?;
            let writer = enc.write_header().map_err(png_err)?;
            Ok(Stream { bytes, writer })
        };
        Ok(ApngEncoder {
            want: (width, height),
            added: 0,
            grey: Some(stream(true)?),
            rgb: stream(false)?,
        })
    }

    /// The next frame.
    pub fn add(&mut self, frame: &Image) -> Result<(), PreviewError> {
        self.added += 1;
        if (frame.width, frame.height) != self.want {
            return Err(PreviewError::FrameSize {
                index: self.added,
                got: (frame.width, frame.height),
                want: self.want,
            });
        }
        if !frame.is_grey() {
            self.grey = None;
        }
        if let Some(grey) = &mut self.grey {
            grey.writer
                .write_image_data(&samples(frame, true))
                .map_err(png_err)?;
        }
        self.rgb
            .writer
            .write_image_data(&samples(frame, false))
            .map_err(png_err)
    }

    /// The file's bytes (every frame announced must have been added).
    pub fn finish(self) -> Result<Vec<u8>, PreviewError> {
        let kept = self.grey.unwrap_or(self.rgb);
        kept.writer.finish().map_err(png_err)?;
        Ok(kept.bytes.0.take())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(w: u32, h: u32, v: u8) -> Image {
        Image {
            width: w,
            height: h,
            rgba: [v, v, v, 255].repeat((w * h) as usize),
        }
    }

    #[test]
    fn frames_decode_in_order_with_the_delay() {
        let frames = [solid(3, 2, 0), solid(3, 2, 128), solid(3, 2, 255)];
        let bytes = encode_apng(&frames, 12).unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        let actl = *reader.info().animation_control().unwrap();
        assert_eq!((actl.num_frames, actl.num_plays), (3, 0));
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        for want in [0u8, 128, 255] {
            reader.next_frame(&mut buf).unwrap();
            let fctl = reader.info().frame_control().unwrap();
            assert_eq!((fctl.delay_num, fctl.delay_den), (1, 12));
            // Grey frames are stored one byte a pixel.
            assert!(buf[..6].iter().all(|&b| b == want), "{:?}", &buf[..6]);
        }
    }

    #[test]
    fn a_colour_frame_after_grey_ones_makes_the_file_rgb() {
        let mut red = solid(2, 2, 0);
        red.rgba[0] = 255;
        let frames = [solid(2, 2, 40), solid(2, 2, 80), red];
        let bytes = encode_apng(&frames, 5).unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        assert_eq!(reader.info().color_type, png::ColorType::Rgb);
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        for want in [[40u8, 40, 40], [80, 80, 80], [255, 0, 0]] {
            reader.next_frame(&mut buf).unwrap();
            assert_eq!(&buf[..3], &want);
        }
    }

    #[test]
    fn empty_or_mismatched_frames_are_refused() {
        assert_eq!(encode_apng(&[], 12), Err(PreviewError::NoFrames));
        assert!(matches!(
            encode_apng(&[solid(2, 2, 0), solid(2, 3, 0)], 12),
            Err(PreviewError::FrameSize { index: 2, .. })
        ));
    }
}
