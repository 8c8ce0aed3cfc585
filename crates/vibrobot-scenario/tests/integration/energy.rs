//! The energy balance on every shipped scenario: input work = stored-energy change + losses,
//! to integrator tolerance.

use vibrobot_scenario::{Model, Scenario};

use crate::common::shipped;

#[test]
fn every_shipped_scenario_balances_its_energy() {
    let names = shipped();
    assert!(names.len() >= 10);
    for path in names {
        let s = Scenario::load(&path, &[]).unwrap();
        if s.is_multibody() {
            continue;
        }
        let (model, _) = Model::from_scenario(&s).unwrap();
        let run = model.run_scenario(&s).unwrap();
        let e = run.summary.energy.expect("a lumped run accounts its energy");
        let name = path.file_name().unwrap().to_string_lossy();
        println!(
            "{name}: W_in = {:.6e} J, residual {:.2e} J ({:.2e} of W_in), losses {:?}, CoT {:?}",
            e.input_work_j,
            e.residual_j,
            e.relative_residual.unwrap_or(f64::NAN),
            e.losses.iter().filter(|(_, v)| *v != 0.0).collect::<Vec<_>>(),
            e.cost_of_transport
        );
        assert!(e.input_work_j > 0.0, "{name}: every shipped scenario is driven");
        let rel = e.relative_residual.unwrap();
        assert!(rel < 1e-7, "{name}: energy residual {:e} J is {rel:e} of the input work", e.residual_j);
    }
}
