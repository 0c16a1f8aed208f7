//! Predicted 2D scene graphs (JSON Lines), with the class and predicate counts from the first
//! two bytes. Never a panic; every accepted line writes back and reads back equal.
#![no_main]
use std::io::Write as _;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let [classes, predicates, rest @ ..] = data else {
        return;
    };
    let path = std::env::temp_dir().join(format!("fuzz-predicted-{}.jsonl", std::process::id()));
    let Ok(mut file) = std::fs::File::create(&path) else {
        return;
    };
    if file.write_all(rest).is_err() {
        return;
    }
    drop(file);
    let (classes, predicates) = (usize::from(*classes % 8), usize::from(*predicates % 8));
    if let Ok(frames) = schema::predicted_2dsg::read(&path, classes, predicates) {
        for frame in frames {
            match frame {
                schema::predicted_2dsg::PredictedFrame::V1(frame) => {
                    let line = frame.to_line().expect("an accepted frame is finite");
                    let back: schema::predicted_2dsg::Predicted2dsgFrame =
                        serde_json::from_str(&line).expect("reads its own output");
                    assert_eq!(back, frame);
                }
                schema::predicted_2dsg::PredictedFrame::V2(frame) => {
                    let line = frame.to_line().expect("an accepted frame is finite");
                    let back: schema::predicted_2dsg::EgtrFrame =
                        serde_json::from_str(&line).expect("reads its own output");
                    assert_eq!(back, frame);
                }
            }
        }
    }
});
