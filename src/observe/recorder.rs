//! Full time history, only for variants the user asks to record.

use super::Observer;
use crate::model::ResponseSample;

/// Every sample, kept.
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    /// The samples in time order.
    pub samples: Vec<ResponseSample>,
}

impl Observer for Recorder {
    fn observe(&mut self, s: &ResponseSample) {
        self.samples.push(*s);
    }
}
