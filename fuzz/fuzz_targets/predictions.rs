//! The FROSS predictions file, as `eval` reads it (serde then validation). Never a panic; an
//! accepted file writes back to the same bytes' meaning.
#![no_main]
use std::path::Path;

use schema::predictions::Predictions;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(predictions) = serde_json::from_slice::<Predictions>(data) else {
        return;
    };
    if predictions.validate(Path::new("p.json")).is_ok() {
        let bytes = predictions.to_json_bytes().expect("serialises");
        let back: Predictions = serde_json::from_slice(&bytes).expect("reads its own output");
        assert_eq!(back, predictions);
        for scene in &predictions.scenes {
            for edge in &scene.edges {
                let _ = edge.top_predicate();
            }
        }
    }
});
