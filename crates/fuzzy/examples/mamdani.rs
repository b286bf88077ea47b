//! A standalone Mamdani system with `biped-fuzzy` alone: a fan's duty
//! cycle from a room temperature (no robot, no control loop).
//!
//! ```sh
//! cargo run -p biped-fuzzy --example mamdani
//! ```

use biped_fuzzy::{Engine, FuzzyError, InferenceConfig, LinguisticVariable, Membership};

fn main() -> Result<(), FuzzyError> {
    let temperature = LinguisticVariable::from_memberships(
        "temperature [°C]",
        10.0,
        40.0,
        [
            ("cold", Membership::ZShape { a: 15.0, b: 20.0 }),
            ("comfortable", Membership::Triangle { a: 17.0, b: 22.0, c: 27.0 }),
            ("hot", Membership::SShape { a: 24.0, b: 32.0 }),
        ],
    )?;
    let duty = LinguisticVariable::from_memberships(
        "fan duty [-]",
        0.0,
        1.0,
        [
            ("off", Membership::Triangle { a: 0.0, b: 0.0, c: 0.3 }),
            ("low", Membership::Triangle { a: 0.1, b: 0.4, c: 0.7 }),
            ("high", Membership::Triangle { a: 0.5, b: 1.0, c: 1.0 }),
        ],
    )?;
    let engine = Engine::siso(
        temperature,
        duty,
        &[("cold", "off"), ("comfortable", "low"), ("hot", "high")],
        InferenceConfig::product_max(0.0),
    )?;
    let mut last = f64::NEG_INFINITY;
    for t in [12.0, 18.0, 22.0, 26.0, 30.0, 38.0] {
        let d = engine.eval_scalar(t);
        println!("{t:5.1} °C -> duty {d:.3}");
        // warmer never runs the fan slower
        assert!(d >= last - 1e-12, "duty fell from {last} to {d} at {t} °C");
        last = d;
    }
    Ok(())
}
