//! Animated previews as APNG: one animation frame per drawn frame, looping
//! forever. Browsers and most image viewers play APNG; viewers that do not
//! show the first frame.

use super::{Image, PreviewError, png_bytes};

/// An APNG file of `frames` (all the same size) shown at `fps` frames a
/// second, looping forever (greyscale when every frame is grey, else RGB). The first frame is also the still image that
/// viewers without APNG support show.
pub fn encode_apng(frames: &[Image], fps: u16) -> Result<Vec<u8>, PreviewError> {
    let first = frames.first().ok_or(PreviewError::NoFrames)?;
    let want = (first.width, first.height);
    for (i, f) in frames.iter().enumerate() {
        if (f.width, f.height) != want {
            return Err(PreviewError::FrameSize {
                index: i + 1,
                got: (f.width, f.height),
                want,
            });
        }
    }
    let count =
        u32::try_from(frames.len()).map_err(|_| PreviewError::Png("too many frames".into()))?;
    png_bytes(frames, want.0, want.1, Some((count, fps)))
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
    fn empty_or_mismatched_frames_are_refused() {
        assert_eq!(encode_apng(&[], 12), Err(PreviewError::NoFrames));
        assert!(matches!(
            encode_apng(&[solid(2, 2, 0), solid(2, 3, 0)], 12),
            Err(PreviewError::FrameSize { index: 2, .. })
        ));
    }
}
