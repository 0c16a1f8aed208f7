//! The command line on the golden fixture dataset: `export-2dsg` reproduces the published
//! `2DSG/` files byte for byte.

use workspace_tests::{fixture_dataset, fross_fixture, run_cli};

#[test]
fn export_2dsg_reproduces_the_published_files() {
    let dataset = fixture_dataset().expect("fixture copy");
    let root = dataset.path().display().to_string();
    run_cli(["export-2dsg", "--dataset", &root]).expect("export-2dsg");
    for name in ["train.json", "val.json", "test.json", "rel.json"] {
        let ours = std::fs::read(dataset.path().join("2DSG").join(name)).expect("written");
        let published = std::fs::read(fross_fixture().join("2DSG").join(name)).expect("fixture");
        assert!(
            ours == published,
            "2DSG/{name} differs from the published file"
        );
    }
}
