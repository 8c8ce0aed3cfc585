//! The robot in rapier: bodies, joints, the one-way clutches and the exciter forces.
//!
//! Axes: `x` forward, `y` up, `z` to the left; gravity `-9.81 y`. The frame is a box
//! carried by four solid-sphere wheels on revolute joints about the lateral axis. Rolling
//! forward turns a wheel by a positive angle about `-z` relative to the frame.
//!
//! **One-way clutch.** A revolute joint's motor is symmetric and cannot let a wheel turn one
//! way only; a joint limit can. Before every step each wheel joint is re-based so that its
//! current angle is zero, and limited to `[0, 1.5]` rad: the wheel may turn forward freely
//! (1.5 rad is far more than a step's rotation) but not backward. What the solver lets through
//! is measured after every step as the backward slip.
//!
//! Impulse joints are used (not multibody joints, whose default damping jams light wheels).

use rapier3d_f64::prelude::*;
use vibrobot_core::chassis::{AXLE_BELOW_CENTRE, FRAME_HEIGHT, FRAME_LENGTH, FRAME_WIDTH};
use vibrobot_core::excitation::{reduced_phase, Excitation, Waveform};

use crate::params::{Exciter, MultibodyParams, RotorModel, GRAVITY};

/// The wheels, in the order front-left, front-right, rear-left, rear-right.
pub const WHEELS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// Frame box half-extents (length, height, width), m.
const FRAME_HALF: (f64, f64, f64) = (0.5 * FRAME_LENGTH, 0.5 * FRAME_HEIGHT, 0.5 * FRAME_WIDTH);
/// Settling time before a run starts, s.
const SETTLE_S: f64 = 0.05;
/// Radius of the (collision-free) rotor and plunger spheres, m.
const SMALL: f64 = 0.004;

/// One wheel: its body, collider and clutch joint.
struct Wheel {
    body: RigidBodyHandle,
    collider: ColliderHandle,
    joint: ImpulseJointHandle,
}

/// What one step measured.
#[derive(Debug, Clone, Copy, Default)]
pub struct Measure {
    /// Position of the frame's centre along `x`, m.
    pub x1: f64,
    /// Speed of the frame's centre along `x`, m/s.
    pub v1: f64,
    /// Height of the frame's centre above the ground, m.
    pub height: f64,
    /// The frame's rotation about the lateral axis `z`, rad (positive: nose up).
    pub pitch: f64,
    /// Plunger position along `x`, m (solenoid; 0 for the centrifugal robot).
    pub x2: f64,
    /// Plunger speed along `x`, m/s (solenoid; 0 for the centrifugal robot).
    pub v2: f64,
    /// Normal load of each wheel, N.
    pub loads: [f64; 4],
    /// Backward rotation each clutch let through in this step, rad.
    pub slips: [f64; 4],
    /// Exciter position relative to the frame, for drawing: rotor angle (rad) or plunger
    /// displacement (m).
    pub exciter: f64,
}

/// The simulated robot.
pub struct Robot3d {
    world: PhysicsWorld,
    frame: RigidBodyHandle,
    wheels: Vec<Wheel>,
    ground: ColliderHandle,
    /// The plunger (solenoid robot).
    mover: Option<RigidBodyHandle>,
    params: MultibodyParams,
    excitation: Excitation,
    step: u64,
}

fn chassis_groups() -> InteractionGroups {
    InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And)
}

impl Robot3d {
    /// The robot `p` in a new rapier world, settled on the ground under gravity.
    pub fn new(p: &MultibodyParams) -> Robot3d {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, -GRAVITY, 0.0);
        world.integration_parameters.dt = p.time_step_s;
        world.integration_parameters.num_solver_iterations = p.solver_iterations;
        let rw = p.wheel_radius_m;
        let ground_body =
            world.bodies.insert(RigidBodyBuilder::fixed().translation(Vector::new(0.0, -0.05, 0.0)));
        let ground = world.colliders.insert_with_parent(
            ColliderBuilder::cuboid(1000.0, 0.05, 10.0).friction(p.friction).collision_groups(
                InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And),
            ),
            ground_body,
            &mut world.bodies,
        );
        let (hx, hy, hz) = FRAME_HALF;
        let frame_y = rw + AXLE_BELOW_CENTRE;
        let frame_mass = p.m1;
        let frame = world
            .bodies
            .insert(RigidBodyBuilder::dynamic().translation(Vector::new(0.0, frame_y, 0.0)).can_sleep(false));
        world.colliders.insert_with_parent(
            ColliderBuilder::cuboid(hx, hy, hz).mass(frame_mass).collision_groups(chassis_groups()),
            frame,
            &mut world.bodies,
        );
        let axle = Vector::new(0.0, p.exciter_height_m, 0.0);
        if let Exciter::Centrifugal { m2, .. } = p.exciter {
            // The rotor's mass rides on the frame at its axle.
            world.colliders.insert_with_parent(
                ColliderBuilder::ball(SMALL)
                    .translation(axle)
                    .mass(m2)
                    .collision_groups(InteractionGroups::none()),
                frame,
                &mut world.bodies,
            );
        }
        let (dx, dz) = (0.5 * p.wheelbase_m, 0.5 * p.track_m);
        let mut wheels = Vec::new();
        for (sx, sz) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let body = world.bodies.insert(
                RigidBodyBuilder::dynamic().translation(Vector::new(sx * dx, rw, sz * dz)).can_sleep(false),
            );
            let collider = world.colliders.insert_with_parent(
                ColliderBuilder::ball(rw)
                    .mass(p.wheel_mass_kg)
                    .friction(p.friction)
                    .collision_groups(chassis_groups()),
                body,
                &mut world.bodies,
            );
            let joint = RevoluteJointBuilder::new(-Vector::Z)
                .local_anchor1(Vector::new(sx * dx, -AXLE_BELOW_CENTRE, sz * dz))
                .local_anchor2(Vector::ZERO)
                .contacts_enabled(false)
                .limits([0.0, 1.5]);
            let joint = world.impulse_joints.insert(frame, body, joint, true);
            wheels.push(Wheel { body, collider, joint });
        }
        let w = std::f64::consts::TAU * p.frequency_hz;
        let (mover, amplitude, waveform) = match p.exciter {
            Exciter::Centrifugal { m2, r, .. } => (None, m2 * r * w * w, Waveform::Harmonic),
            Exciter::Solenoid { m2, amplitude_n, waveform, .. } => {
                let body = world.bodies.insert(
                    RigidBodyBuilder::dynamic()
                        .translation(Vector::new(0.0, frame_y, 0.0) + axle)
                        .can_sleep(false),
                );
                world.colliders.insert_with_parent(
                    ColliderBuilder::ball(SMALL).mass(m2).collision_groups(InteractionGroups::none()),
                    body,
                    &mut world.bodies,
                );
                let joint = PrismaticJointBuilder::new(Vector::X)
                    .local_anchor1(axle)
                    .local_anchor2(Vector::ZERO)
                    .contacts_enabled(false);
                world.impulse_joints.insert(frame, body, joint, true);
                (Some(body), amplitude_n, waveform)
            }
        };
        // The phase as the lumped models take it (validated by `MultibodyParams::validate`).
        let phase_rad = reduced_phase(p.phase_rad).unwrap_or(p.phase_rad);
        let excitation = Excitation { amplitude, frequency_hz: p.frequency_hz, phase_rad, waveform };
        let mut robot = Robot3d { world, frame, wheels, ground, mover, params: *p, excitation, step: 0 };
        robot.settle();
        robot
    }

    /// Lets the robot settle onto its wheels with the exciter off, so that the run starts from
    /// the static equilibrium (the contacts are compliant and the bodies start just touching).
    fn settle(&mut self) {
        let steps = (SETTLE_S / self.params.time_step_s).ceil() as usize;
        for _ in 0..steps {
            self.rebase_clutches();
            self.world.step();
        }
        // Start at rest: drop what is left of the settling motion.
        let handles: Vec<RigidBodyHandle> = self.world.bodies.iter().map(|(h, _)| h).collect();
        for h in handles {
            let b = &mut self.world.bodies[h];
            b.set_linvel(Vector::ZERO, true);
            b.set_angvel(Vector::ZERO, true);
        }
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.params.time_step_s
    }

    /// Solenoid force at time `t`, N.
    fn solenoid_force(&self, t: f64) -> f64 {
        self.excitation.force(t, self.excitation.level_after(t))
    }

    /// Plunger displacement and speed relative to the frame, along the frame's x axis.
    fn plunger_relative(&self) -> (f64, f64, Vector) {
        let fb = &self.world.bodies[self.frame];
        let pb = &self.world.bodies[self.mover.expect("solenoid has a plunger")];
        let axis = *fb.rotation() * Vector::X;
        let rest = fb.translation() + *fb.rotation() * Vector::new(0.0, self.params.exciter_height_m, 0.0);
        let d = (pb.translation() - rest).dot(axis);
        let v = (pb.linvel() - fb.linvel()).dot(axis);
        (d, v, axis)
    }

    /// Applies the exciter forces for the step starting now (evaluated at mid-step).
    fn apply_forces(&mut self) {
        let t = self.time() + 0.5 * self.params.time_step_s;
        for h in [Some(self.frame), self.mover].into_iter().flatten() {
            self.world.bodies[h].reset_forces(true);
            self.world.bodies[h].reset_torques(true);
        }
        match self.params.exciter {
            Exciter::Centrifugal { rotor, .. } => {
                // Bearing force of the constant-speed rotor, at its axle.
                let phase = self.excitation.omega() * t + self.excitation.phase_rad;
                let f0 = self.excitation.amplitude;
                let vertical = if rotor == RotorModel::Full { f0 * phase.sin() } else { 0.0 };
                let fb = &mut self.world.bodies[self.frame];
                let at =
                    fb.translation() + *fb.rotation() * Vector::new(0.0, self.params.exciter_height_m, 0.0);
                fb.add_force_at_point(Vector::new(f0 * phase.cos(), vertical, 0.0), at, true);
            }
            Exciter::Solenoid { k1, c1, k2, c2, delta0, .. } => {
                let (d, v, axis) = self.plunger_relative();
                let contact = if d >= delta0 { k2 * (d - delta0) + c2 * v } else { 0.0 };
                // N on the frame, -N on the plunger (spring, damper, buffer and solenoid).
                let n = self.solenoid_force(t) + k1 * d + c1 * v + contact;
                self.world.bodies[self.frame].add_force(axis * n, true);
                self.world.bodies[self.mover.expect("plunger")].add_force(-axis * n, true);
            }
        }
    }

    /// Re-bases every clutch joint at its current angle (see the module docs).
    fn rebase_clutches(&mut self) {
        let r1 = *self.world.bodies[self.frame].rotation();
        for wheel in &self.wheels {
            let r2 = *self.world.bodies[wheel.body].rotation();
            let joint = self.world.impulse_joints.get_mut(wheel.joint, false).expect("wheel joint");
            let mut frame2 = joint.data.local_frame2;
            frame2.rotation = r2.inverse() * r1 * joint.data.local_frame1.rotation;
            joint.data.set_local_frame2(frame2);
        }
    }

    /// The measurement of the initial state (no step taken).
    pub fn step_zero(&self) -> Measure {
        self.measure()
    }

    /// Advances one time step and measures the result.
    pub fn step(&mut self) -> Measure {
        self.rebase_clutches();
        self.apply_forces();
        self.world.step();
        self.step += 1;
        self.measure()
    }

    fn measure(&self) -> Measure {
        let dt = self.params.time_step_s;
        let fb = &self.world.bodies[self.frame];
        let r1 = *fb.rotation();
        let mut m = Measure {
            x1: fb.translation().x,
            v1: fb.linvel().x,
            height: fb.translation().y,
            pitch: r1.to_scaled_axis().z,
            ..Measure::default()
        };
        for (i, wheel) in self.wheels.iter().enumerate() {
            m.loads[i] = self
                .world
                .narrow_phase
                .contact_pair(self.ground, wheel.collider)
                .map_or(0.0, |pair| pair.total_impulse().y / dt);
            let joint = self.world.impulse_joints.get(wheel.joint).expect("wheel joint");
            let r2 = *self.world.bodies[wheel.body].rotation();
            let angle = joint.data.as_revolute().expect("revolute").angle(&r1, &r2);
            m.slips[i] = (-angle).max(0.0);
        }
        if let Some(h) = self.mover {
            let b = &self.world.bodies[h];
            m.x2 = b.translation().x;
            m.v2 = b.linvel().x;
            m.exciter = self.plunger_relative().0;
        } else {
            m.exciter = self.excitation.omega() * self.time() + self.excitation.phase_rad;
        }
        m
    }
}
