//! The trajectory building blocks against independently computed values.

use glam::{DQuat, DVec3};
use renderer::trajectory::{CubicSpline, RotationSpline, pnoise1, quat_from_rotvec};

fn fixture(path: &str) -> serde_json::Value {
    let full = format!("{}/../tests/fixtures/{path}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&full).expect("fixture present");
    serde_json::from_str(&text).expect("fixture is JSON")
}

#[test]
fn pnoise1_spec_values() {
    // docs/replica-format.md section 6.4 (values of the PyPI `noise` 1.2.2 build), 8 digits.
    let cases = [
        (0.025, 0.07992929),
        (0.5, 0.7),
        (1.3, 0.14609277),
        (2.725, 0.05735269),
        (5.5, -0.5),
        (89.975, -0.06005321),
    ];
    for (x, expected) in cases {
        let got = pnoise1(x);
        assert!(
            (got - expected).abs() < 5e-8,
            "pnoise1({x}) = {got}, expected {expected}"
        );
    }
}

#[test]
fn pnoise1_whole_fixture_table_bit_exact() {
    let table = fixture("poses/pnoise1_table.json");
    let xs = table["x"].as_array().expect("x array");
    let values = table["value"].as_array().expect("value array");
    assert_eq!(xs.len(), values.len());
    assert!(xs.len() > 8000, "the table covers the jitter inputs");
    let mut mismatches = 0;
    for (x, v) in xs.iter().zip(values) {
        let x = x.as_f64().expect("number");
        let v = v.as_f64().expect("number");
        // Float32 results widened to f64: equal bits, and +0/-0 compare equal.
        if pnoise1(x) != v {
            mismatches += 1;
            eprintln!("pnoise1({x}) = {}, published {v}", pnoise1(x));
        }
    }
    assert_eq!(mismatches, 0);
}

fn close3(a: DVec3, b: [f64; 3], tolerance: f64) {
    let b = DVec3::from_array(b);
    assert!((a - b).abs().max_element() < tolerance, "{a} vs {b}");
}

#[test]
fn not_a_knot_spline_reproduces_a_cubic() {
    // Not-a-knot splines are exact on cubic polynomials: p(t) = (t^3 - 2t^2 + 1, -t^3/4 + t, 3).
    let p = |t: f64| DVec3::new(t * t * t - 2.0 * t * t + 1.0, -0.25 * t * t * t + t, 3.0);
    let knots = [0.0, 1.0, 2.5, 4.0, 7.0, 8.0];
    let values: Vec<DVec3> = knots.iter().map(|&t| p(t)).collect();
    let spline = CubicSpline::new(&knots, &values).expect("valid");
    for t in [0.0, 0.3, 1.0, 2.0, 3.9, 5.5, 7.99, 8.0] {
        assert!((spline.evaluate(t) - p(t)).length() < 1e-10, "t = {t}");
    }
}

#[test]
fn spline_matches_scipy() {
    // scipy 1.13.1: CubicSpline([0,3,5,9,10,14], y)(t), printed with repr.
    let knots = [0.0, 3.0, 5.0, 9.0, 10.0, 14.0];
    let values = [
        [0.0, 1.0, 2.0],
        [1.0, -1.0, 0.5],
        [2.0, 0.0, 0.0],
        [-1.0, 3.0, 1.0],
        [0.5, 0.5, 0.5],
        [2.0, 2.0, -2.0],
    ]
    .map(DVec3::from_array);
    let spline = CubicSpline::new(&knots, &values).expect("valid");
    let expected = [
        (
            0.5,
            [-0.3812618520859671, 0.49915060050568916, 1.8165692161820484],
        ),
        (
            4.0,
            [1.8266750948166877, -0.8216182048040456, 0.10821744627054358],
        ),
        (
            7.25,
            [-0.3682193722345133, 3.219213219026548, 0.7666784775995574],
        ),
        (
            9.5,
            [-0.40110224399494315, 1.9210058470290772, 0.8065621049304678],
        ),
        (
            13.0,
            [4.511757269279395, -3.4573957016434917, -1.8366624525916557],
        ),
    ];
    for (t, e) in expected {
        close3(spline.evaluate(t), e, 1e-12);
    }
    for (k, v) in knots.iter().zip(&values) {
        assert!((spline.evaluate(*k) - *v).length() < 1e-14);
    }
    // Three knots: the parabola (scipy: CubicSpline([0,2,5], ...)).
    let spline = CubicSpline::new(
        &[0.0, 2.0, 5.0],
        &[[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [-1.0, 0.0, 4.0]].map(DVec3::from_array),
    )
    .expect("valid");
    close3(
        spline.evaluate(1.0),
        [0.7333333333333334, 1.3333333333333335, 1.7333333333333334],
        1e-13,
    );
    close3(
        spline.evaluate(3.5),
        [0.5250000000000001, 1.7499999999999996, 4.025],
        1e-13,
    );
}

fn quat_close(a: DQuat, xyzw: [f64; 4], tolerance: f64) {
    let b = DQuat::from_array(xyzw);
    // Same rotation: q or -q.
    let d = (a - b).length().min((a + b).length());
    assert!(d < tolerance, "{a} vs {b}");
}

#[test]
fn rotation_spline_matches_scipy() {
    // scipy 1.13.1: RotationSpline([0,10,20,40,45], Rotation.from_euler('XYZ', angles, degrees))
    // with angles [[-10,20,30],[0,15,40],[-30,45,30],[20,45,90],[25,40,100]]; quaternions xyzw.
    let knots = [
        [
            -0.03813457647485015,
            0.18930785741199999,
            0.2392983377447303,
            0.9515485246437885,
        ],
        [
            0.044642586970855824,
            0.12265449964846552,
            0.3390941135865684,
            0.9316534201490776,
        ],
        [
            -0.13529902503654923,
            0.41893669686035134,
            0.13529902503654923,
            0.8876262680160252,
        ],
        [
            0.3799281965909152,
            0.15304591873303097,
            0.6903455270798546,
            0.5963678105290181,
        ],
        [
            0.38652657766594684,
            0.058831817500471895,
            0.7503665291238246,
            0.5329972738936911,
        ],
    ]
    .map(DQuat::from_array);
    let times = [0.0, 10.0, 20.0, 40.0, 45.0];
    let spline = RotationSpline::new(&times, &knots).expect("valid");
    let expected = [
        (
            5.0,
            [
                0.02448719497526197,
                0.13074584697351108,
                0.31241390294597354,
                0.9405867604997885,
            ],
        ),
        (
            15.0,
            [
                -0.05307543028396564,
                0.26276447636915307,
                0.23779164556669954,
                0.933591432028646,
            ],
        ),
        (
            33.0,
            [
                0.21346327383241714,
                0.35132424333206813,
                0.49894249732598667,
                0.7629292831802985,
            ],
        ),
        (
            44.0,
            [
                0.3866391294652277,
                0.07711709833957328,
                0.7396890982888905,
                0.5453651754399281,
            ],
        ),
    ];
    for (t, e) in expected {
        quat_close(spline.evaluate(t), e, 1e-12);
    }
    for (t, q) in times.iter().zip(&knots) {
        quat_close(spline.evaluate(*t), q.to_array(), 1e-14);
    }
    // Three knots (one interior unknown) and two knots (constant angular rate).
    let spline = RotationSpline::new(&times[..3], &knots[..3]).expect("valid");
    quat_close(
        spline.evaluate(5.0),
        [
            0.019812194818933662,
            0.13269344267919916,
            0.30791301938020277,
            0.9419073732074539,
        ],
        1e-12,
    );
    quat_close(
        spline.evaluate(15.0),
        [
            -0.02979113686245879,
            0.2537701375596589,
            0.2613903927718837,
            0.9307998001793696,
        ],
        1e-12,
    );
    let spline = RotationSpline::new(&times[..2], &knots[..2]).expect("valid");
    quat_close(
        spline.evaluate(4.0),
        [
            -0.0050224088277413025,
            0.1630591797893097,
            0.27996235769943273,
            0.9460483907112678,
        ],
        1e-12,
    );
    // Sign of the stored quaternion does not matter.
    let flipped: Vec<DQuat> = knots
        .iter()
        .enumerate()
        .map(|(i, q)| if i % 2 == 1 { -*q } else { *q })
        .collect();
    let spline = RotationSpline::new(&times, &flipped).expect("valid");
    quat_close(spline.evaluate(15.0), expected[1].1, 1e-12);
}

#[test]
fn rotvec_of_a_known_rotation() {
    // 90 degrees about z.
    let q = quat_from_rotvec(DVec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
    let h = std::f64::consts::FRAC_1_SQRT_2;
    quat_close(q, [0.0, 0.0, h, h], 1e-15);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    assert!(CubicSpline::new(&[0.0], &[DVec3::ZERO]).is_err());
    assert!(CubicSpline::new(&[0.0, 0.0], &[DVec3::ZERO, DVec3::ONE]).is_err());
    assert!(
        RotationSpline::new(
            &[0.0, 1.0],
            &[DQuat::IDENTITY, DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)]
        )
        .is_err()
    );
}
