//! A drawing backend's failure in words.
//!
//! plotters' bitmap backend shows its errors in Debug form (`IOError(Os {
//! code: 28, kind: StorageFull, .. })`), which reached the user as is; the
//! cause underneath has a proper message.

use std::error::Error;

use plotters::drawing::DrawingAreaErrorKind;
use plotters_backend::DrawingErrorKind;
use plotters_bitmap::BitMapBackendError;

/// `e` as a sentence: for a backend's failure its cause (`No space left on
/// device (os error 28)`), not its Debug form.
pub fn describe<E: Error + Send + Sync + 'static>(e: &DrawingAreaErrorKind<E>) -> String {
    match e {
        DrawingAreaErrorKind::BackendError(DrawingErrorKind::DrawingError(inner)) => cause(inner),
        DrawingAreaErrorKind::BackendError(DrawingErrorKind::FontError(font)) => format!("font: {font}"),
        other => other.to_string(),
    }
}

fn cause(e: &(dyn Error + 'static)) -> String {
    match e.downcast_ref::<BitMapBackendError>() {
        Some(BitMapBackendError::IOError(io)) => io.to_string(),
        Some(BitMapBackendError::ImageError(image)) => image.to_string(),
        Some(BitMapBackendError::InvalidBuffer) => "the pixel buffer has the wrong size".into(),
        _ => e.to_string(),
    }
}
