//! The files of a steady-state run (`vibrobot steady`): `steady.json` and `strobe.csv`.

use serde_json::Value as Json;
use vibrobot_core::steady::SteadyState;
use vibrobot_scenario::{Model, Scenario};

use crate::sweep::StudyOptions;

/// `steady.json`: the model, its parameters, the steady-state result, the settings it was
/// found with and the integrator's work.
pub fn steady_json(model: &Model, s: &Scenario, options: &StudyOptions, st: &SteadyState) -> Json {
    serde_json::json!({
        "robot": model.kind(),
        "parameters": model.parameters_json(),
        "periodicity": st.periodicity.label(),
        "converged": st.converged,
        "transient_s": st.transient_s,
        "steady_mean_speed_m_s": st.steady_mean_speed_m_s,
        "reference_mean_speed_m_s": model.reference_mean_speed(),
        "min_speed_m_s": st.min_speed_m_s,
        "max_speed_m_s": st.max_speed_m_s,
        "min_accel_m_s2": st.min_accel_m_s2,
        "max_accel_m_s2": st.max_accel_m_s2,
        "events_per_period": st.events_per_period_by_name(),
        "steady_mean_input_power_w": st.steady_mean_input_power_w,
        "steady_cost_of_transport": st.steady_cost_of_transport,
        "steady_speed_per_power_m_per_j": st.speed_per_power_m_per_j(),
        "steady_no_net_input_power": st.steady_no_net_input_power,
        "t_end_s": st.t_end_s,
        "time_limit_s": s.t_end(),
        "settings": options,
        "integrator": {
            "accepted_steps": st.stats.accepted_steps,
            "rejected_steps": st.stats.rejected_steps,
            "rhs_evals": st.stats.rhs_evals,
        },
    })
}

/// `strobe.csv`: the stroboscopic samples `t` and the model's relative state, one per period.
pub fn strobe_csv(model: &Model, st: &SteadyState) -> String {
    let mut strobe = format!("t,{}\n", model.relative_names().join(","));
    for (t, v) in &st.strobe {
        let vals: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
        strobe += &format!("{t},{}\n", vals.join(","));
    }
    strobe
}
