//! The examples of `--help`: a short overview at the top level, each subcommand its own.

/// `vibrobot --help`: one line per kind of work, each with the command that shows more.
pub const OVERVIEW: &str = "\
Examples (each subcommand's --help shows its own):
  vibrobot reproduce                                   # the paper's Figs. 5-8 and report.md in out/reproduce
  vibrobot run scenarios/fig6_centrifugal_6hz_1s.toml  # one scenario into out/fig6_centrifugal_6hz_1s
  vibrobot sweep scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12:100
  vibrobot keys                                        # every scenario key with unit, default and range
  vibrobot serve --open                                # the interactive page on http://127.0.0.1:8080

Output directories: without --out, a command writes into out/<scenario file name>, with -<command>
appended for the studies (out/solenoid_damped-sweep) and +KEY=VALUE for each --set
(out/fig8_centrifugal_6hz_3s+excitation.frequency_hz=9), so that a run with other overrides never
replaces the file's own output. The next run of the same name replaces a directory whole; vibrobot
replaces only directories it wrote.";

pub const RUN: &str = "\
Examples:
  vibrobot run scenarios/fig6_centrifugal_6hz_1s.toml  # into out/fig6_centrifugal_6hz_1s
  vibrobot run scenarios/fig8_centrifugal_6hz_3s.toml --set excitation.frequency_hz=9
                                                       # into out/fig8_centrifugal_6hz_3s+excitation.frequency_hz=9
  vibrobot run scenarios/fig7_solenoid_6hz_3s.toml --set robot.body_inertia=physical --out out/physical
  vibrobot run scenarios/fig8_centrifugal_6hz_3s.toml --set robot.model=multibody   # rapier model, animation.svg";

pub const REPRODUCE: &str = "\
Examples:
  vibrobot reproduce                      # Figs. 5-8, the studies and report.md in out/reproduce
  vibrobot reproduce --out /tmp/paper";

pub const ORBIT: &str = "\
Examples:
  vibrobot orbit scenarios/solenoid_damped.toml --set excitation.frequency_hz=10 --set simulation.t_end_s=60
  vibrobot orbit scenarios/solenoid_damped.toml --set excitation.frequency_hz=11.5 --multiple 2";

pub const CONTINUE: &str = "\
Examples:
  vibrobot continue scenarios/solenoid_damped.toml --vary excitation.frequency_hz=3:7   # branch, bifurcations
  vibrobot continue scenarios/solenoid_damped.toml --vary robot.delta0=0.006:0.012 --max-step 0.01
  vibrobot continue scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12 \
    --vary robot.delta0=0.002:0.02 --follow period-doubling   # period-1/period-2 borders";

pub const STEADY: &str = "\
Examples:
  vibrobot steady scenarios/solenoid_damped.toml        # transient, steady speed, periodicity
  vibrobot steady scenarios/fig6_centrifugal_6hz_1s.toml --set simulation.t_end_s=20 --tol 1e-6";

pub const SWEEP: &str = "\
Examples:
  vibrobot sweep scenarios/fig6_centrifugal_6hz_1s.toml --vary excitation.frequency_hz=1:20:1000 --set simulation.t_end_s=10
  vibrobot sweep scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12:100 --vary robot.delta0=0.002:0.02:100
  vibrobot sweep scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12:400 --shard 3/10 --out parts
  vibrobot sweep merge parts --out out/merged          # the shards' part files joined into one table";

pub const BIFURCATION: &str = "\
Examples:
  vibrobot bifurcation scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12:300
  vibrobot bifurcation scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12:300 --continue";

pub const COMPARE: &str = "\
Examples:
  vibrobot compare                                     # the paper's cases into out/compare (compare.md)
  vibrobot compare scenarios/fig8_centrifugal_6hz_3s.toml --set excitation.frequency_hz=12
                                                       # into out/fig8_centrifugal_6hz_3s-compare+excitation.frequency_hz=12";

pub const OPTIMIZE: &str = "\
Examples:
  vibrobot optimize scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12 --vary robot.delta0=0.002:0.02 \\
      --objective max:steady_mean_speed_m_s --constraint 'max_accel_m_s2<=40' --seed 1 --evaluations 1000
  vibrobot optimize scenarios/solenoid_damped.toml --vary excitation.frequency_hz=2:12 \\
      --objective min:steady_cost_of_transport --evaluations 200";

pub const FIT: &str = "\
Examples:
  vibrobot fit scenarios/fig6_centrifugal_6hz_1s.toml --points scenarios/points/paper_centrifugal.toml --vary robot.r=0.001:0.05
  vibrobot run scenarios/solenoid_damped.toml --out out/trace   # a trace to fit: out/trace/timeseries.csv
  vibrobot fit scenarios/solenoid_damped.toml --data out/trace/timeseries.csv --vary robot.c1=0.1:2";

pub const SERVE: &str = "\
Examples:
  vibrobot serve --open                                # http://127.0.0.1:8080 in the default browser
  vibrobot serve --port 0                              # a free port, printed on start";
