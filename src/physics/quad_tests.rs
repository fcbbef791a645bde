//! Flight tests of the quadrotor model in a real Rapier world (gravity 9.81 m/s², dt 1/240 s),
//! for both airframes: hover, a 50 m step, a yaw turn, saturation, the tilt bound, and a head-on
//! collision with its impact. The velocity loop runs at `control_hz` (60 Hz), the attitude and
//! rate loops every physics step.

use super::*;
use glam::DQuat;

/// One quadrotor's controller and the setpoints it flies to.
struct Pilot {
    airframe: Airframe,
    ctl: QuadController,
    limits: FlightLimits,
    saturated: bool,
    max_tilt_rad: f64,
}

fn settings() -> PhysicsSettings {
    PhysicsSettings::default()
}

fn pilot(airframe: Airframe) -> Pilot {
    let s = settings();
    Pilot {
        ctl: QuadController::new(&airframe, s.gravity_mps2),
        limits: FlightLimits {
            speed_mps: airframe.max_speed_mps,
            climb_mps: airframe.max_climb_mps,
            accel_mps2: airframe.gains.max_accel_mps2[0],
            position_gain: s.position_gain,
            velocity_gain: s.velocity_gain,
            mass_kg: airframe.mass_kg,
            gravity_mps2: s.gravity_mps2,
        },
        airframe,
        saturated: false,
        max_tilt_rad: 0.0,
    }
}

fn world(airframes: &[(Airframe, DVec3)]) -> World {
    let specs: Vec<UavSpec> = airframes
        .iter()
        .map(|(a, p)| UavSpec {
            position: *p,
            model: BodyModel::Quadrotor(Box::new(*a)),
        })
        .collect();
    World::with_models(&settings(), 200.0, &specs)
}

/// What drives a pilot: a position setpoint (through `desired_velocity`) or a velocity.
#[derive(Clone, Copy)]
enum Goal {
    Position(DVec3),
    Velocity(DVec3),
}

/// One physics step of UAV `i`'s controller: the velocity loop every `control_every` steps,
/// the attitude loop every step; then its rotor command goes to the world.
fn drive(w: &mut World, i: usize, p: &mut Pilot, goal: Goal, yaw_rad: f64) {
    let s = settings();
    let every = s.control_every();
    let st = w.uav_quad_state(i);
    if w.steps() % every == 0 {
        let v = match goal {
            Goal::Position(sp) => desired_velocity(st.position, sp, &p.limits),
            Goal::Velocity(v) => v,
        };
        let dt = every as f64 * s.dt_s;
        p.ctl
            .update_velocity(&p.airframe, &st, v, yaw_rad, dt, s.gravity_mps2);
    }
    let cmd = p.ctl.update_attitude(&p.airframe, &st, s.dt_s);
    p.saturated |= cmd.saturated;
    p.max_tilt_rad = p.max_tilt_rad.max(tilt_rad(st.attitude));
    assert!(w.set_rotor_thrusts(i, cmd.thrusts_n));
}

const TILT_LIMIT_RAD: f64 = std::f64::consts::FRAC_PI_3;

fn airframes() -> [(&'static str, Airframe); 2] {
    [("cf2x", Airframe::cf2x()), ("f450", Airframe::f450())]
}

#[test]
fn hover_holds_altitude_within_5_cm_for_60_s() {
    for (name, af) in airframes() {
        let start = DVec3::new(0.0, 0.0, 10.0);
        let mut w = world(&[(af, start)]);
        let mut p = pilot(af);
        let (mut worst_z, mut worst_xy) = (0.0f64, 0.0f64);
        for k in 0..(60 * 240) {
            drive(&mut w, 0, &mut p, Goal::Position(start), 0.0);
            w.step();
            if k >= 2 * 240 {
                let e = w.uav_position(0) - start;
                worst_z = worst_z.max(e.z.abs());
                worst_xy = worst_xy.max(e.truncate().length());
            }
        }
        eprintln!(
            "{name}: hover |Δz| max {worst_z:.2e} m, |Δxy| max {worst_xy:.2e} m, tilt max {:.3}°",
            p.max_tilt_rad.to_degrees()
        );
        assert!(worst_z < 0.05, "{name}: {worst_z}");
        assert!(worst_xy < 0.05, "{name}: {worst_xy}");
        assert!(!p.saturated, "{name}");
        assert!(p.max_tilt_rad < TILT_LIMIT_RAD);
    }
}

#[test]
fn a_50_m_step_overshoots_under_10_percent_and_settles() {
    for (name, af) in airframes() {
        let start = DVec3::new(0.0, 0.0, 10.0);
        let goal = start + DVec3::new(50.0, 0.0, 0.0);
        let mut w = world(&[(af, start)]);
        let mut p = pilot(af);
        let (mut overshoot, mut settled_at, mut speed_max) = (0.0f64, None, 0.0f64);
        let steps = 40 * 240;
        for k in 0..steps {
            drive(&mut w, 0, &mut p, Goal::Position(goal), 0.0);
            w.step();
            let pos = w.uav_position(0);
            overshoot = overshoot.max(pos.x - goal.x);
            speed_max = speed_max.max(w.uav_velocity(0).length());
            let inside = (pos - goal).length() < 1.0;
            match (inside, settled_at) {
                (true, None) => settled_at = Some(k + 1),
                (false, Some(_)) => settled_at = None,
                _ => {}
            }
        }
        let t = settled_at.map(|k| k as f64 / 240.0);
        eprintln!(
            "{name}: step overshoot {overshoot:.3} m, settled (< 1 m) at {t:?} s, speed max \
             {speed_max:.2} m/s, tilt max {:.2}°, saturated {}",
            p.max_tilt_rad.to_degrees(),
            p.saturated
        );
        assert!(overshoot < 5.0, "{name}: {overshoot}");
        assert!(t.is_some_and(|t| t < 30.0), "{name}: {t:?}");
        assert!(p.max_tilt_rad < TILT_LIMIT_RAD, "{name}");
        assert!(speed_max <= af.max_speed_mps * 1.1, "{name}: {speed_max}");
    }
}

#[test]
fn a_90_degree_yaw_turn_holds_position() {
    for (name, af) in airframes() {
        let start = DVec3::new(0.0, 0.0, 10.0);
        let mut w = world(&[(af, start)]);
        let mut p = pilot(af);
        let yaw = std::f64::consts::FRAC_PI_2;
        let mut drift = 0.0f64;
        for _ in 0..(10 * 240) {
            drive(&mut w, 0, &mut p, Goal::Position(start), yaw);
            w.step();
            drift = drift.max((w.uav_position(0) - start).length());
        }
        let got = yaw_rad(w.uav_attitude(0));
        eprintln!(
            "{name}: yaw {:.2}°, drift max {drift:.3} m, tilt max {:.2}°",
            got.to_degrees(),
            p.max_tilt_rad.to_degrees()
        );
        assert!((got - yaw).abs() < 3f64.to_radians(), "{name}: {got}");
        assert!(drift < 0.5, "{name}: {drift}");
        assert!(p.max_tilt_rad < TILT_LIMIT_RAD);
    }
}

#[test]
fn an_impossible_climb_reports_saturation() {
    for (name, base) in airframes() {
        // Thrust-to-weight 1.2: a 2 m/s² climb needs 1.2 g of thrust vertically alone.
        let af = Airframe {
            max_thrust_per_rotor_n: 1.2 * base.hover_thrust_per_rotor_n(9.81),
            ..base
        };
        assert_eq!(af.check(9.81), Vec::new());
        let start = DVec3::new(0.0, 0.0, 10.0);
        let mut w = world(&[(af, start)]);
        let mut p = pilot(af);
        for _ in 0..240 {
            drive(&mut w, 0, &mut p, Goal::Velocity(DVec3::Z * 20.0), 0.0);
            w.step();
        }
        let vz = w.uav_velocity(0).z;
        // At most (1.2 − 1) g ≈ 1.96 m/s² up for 1 s.
        assert!(p.saturated, "{name}");
        assert!(vz > 0.5 && vz < 2.0, "{name}: {vz}");
        assert!(p.max_tilt_rad < TILT_LIMIT_RAD);
    }
}

#[test]
fn head_on_quadrotors_collide_and_the_impact_names_the_parts() {
    for (name, af) in airframes() {
        let v = 0.8 * af.max_speed_mps;
        let (a, b) = (DVec3::new(-12.0, 0.0, 10.0), DVec3::new(12.0, 0.0, 10.0));
        let mut w = world(&[(af, a), (af, b)]);
        let mut pilots = [pilot(af), pilot(af)];
        let mut hit = None;
        let mut closing = 0.0;
        let mut second = None;
        let mut tilt_before = 0.0;
        for k in 0..(10 * 240) {
            let [p0, p1] = &mut pilots;
            drive(&mut w, 0, p0, Goal::Velocity(DVec3::X * v), 0.0);
            drive(&mut w, 1, p1, Goal::Velocity(-DVec3::X * v), 0.0);
            let before = w.uav_velocity(0).x - w.uav_velocity(1).x;
            w.step();
            if hit.is_some() && second.is_none() {
                second = w
                    .settled_impacts()
                    .iter()
                    .find(|x| x.0 == Contact::UavUav(0, 1))
                    .map(|x| x.1);
            }
            if hit.is_none() && w.contacts().contains(&Contact::UavUav(0, 1)) {
                hit = Some((k, w.impact(&Contact::UavUav(0, 1))));
                closing = before;
                // Up to the strike (after it they tumble, as crashed airframes do).
                tilt_before = pilots[0].max_tilt_rad.max(pilots[1].max_tilt_rad);
            }
        }
        let (k, impact) = hit.unwrap_or_else(|| panic!("{name}: no contact"));
        let impact = impact.unwrap_or_else(|| panic!("{name}: contact without impact"));
        eprintln!(
            "{name}: contact at {:.3} s, closing {closing:.2} m/s, tilt max before {:.2}°, \
             {impact:?}, after the second step {second:?}",
            k as f64 / 240.0,
            f64::to_degrees(tilt_before)
        );
        assert!(impact.part_b.is_some());
        assert!(
            (impact.relative_speed_mps - closing).abs() < 0.1 * closing,
            "{name}: {} vs {closing}",
            impact.relative_speed_mps
        );
        assert!(impact.normal_speed_mps <= impact.relative_speed_mps + 1e-6);
        assert!(second.is_some_and(|s| s.peak_force_n > 0.0), "{name}");
        assert!(tilt_before < TILT_LIMIT_RAD, "{name}: {tilt_before}");
    }
}

#[test]
fn quadrotor_bodies_have_the_airframe_mass_span_and_parts() {
    let af = Airframe::f450();
    let specs = [
        UavSpec {
            position: DVec3::new(0.0, 0.0, 5.0),
            model: BodyModel::Quadrotor(Box::new(af)),
        },
        UavSpec::from(UavBody {
            position: DVec3::new(1.0, 0.0, 5.0),
            radius_m: 0.5,
            mass_kg: 1.5,
        }),
    ];
    let mut w = World::with_models(&settings(), 100.0, &specs);
    w.hover_all();
    w.step();
    assert!(w.is_quadrotor(0) && !w.is_quadrotor(1));
    assert!((w.uav_mass_kg(0) - 1.5).abs() < 1e-6);
    assert_eq!(w.uav_hull_radius_m(0), af.span_radius_m());
    assert_eq!(w.uav_hull_radius_m(1), 0.5);
    assert_eq!(w.uav_attitude(0), DQuat::IDENTITY);
    let b = &w.world.bodies[w.uav_bodies[0]];
    assert_eq!(b.colliders().len(), 1);
    let hull = &w.world.colliders[b.colliders()[0]];
    assert_eq!(
        hull.shape().as_compound().map(|c| c.shapes().len()),
        Some(5)
    );
    let inertia = b.mass_properties().local_mprops.principal_inertia();
    assert!((f64::from(inertia.x) - 0.029125).abs() < 1e-6, "{inertia}");
    assert!((f64::from(inertia.z) - 0.055225).abs() < 1e-6, "{inertia}");
    // Gap between the quadrotor's span ball (0.375 m) and the ball (0.5 m) 1 m away: 0.125 m,
    // reported once though five of its colliders may be inside the probe.
    let mut near = Vec::new();
    w.uavs_near(1, 1.0, &mut near);
    assert_eq!(near.len(), 1);
    assert!((near[0].1 - 0.125).abs() < 1e-3, "{near:?}");
}

#[test]
fn head_on_balls_report_the_closing_speed_along_the_normal() {
    // Point model, no gravity: two 0.5 m balls at ±5 m closing at 2 × 10 m/s.
    let s = PhysicsSettings {
        gravity_mps2: 0.0,
        ..settings()
    };
    let ball = |x: f64| UavBody {
        position: DVec3::new(x, 0.0, 10.0),
        radius_m: 0.5,
        mass_kg: 1.5,
    };
    let mut w = World::new(&s, 100.0, &[ball(-5.0), ball(5.0)]);
    w.set_velocity(0, DVec3::X * 10.0);
    w.set_velocity(1, -DVec3::X * 10.0);
    let (mut first, mut settled) = (None, None);
    for _ in 0..240 {
        w.step();
        if first.is_some() && settled.is_none() {
            settled = w.settled_impacts().first().map(|x| x.1);
        }
        if first.is_none() {
            first = w.impact(&Contact::UavUav(0, 1));
        }
    }
    let (first, settled) = (first.expect("an impact"), settled.expect("settled"));
    eprintln!("balls: {first:?}, settled force {} N", settled.peak_force_n);
    assert!((first.normal_speed_mps - 20.0).abs() < 2.0, "{first:?}");
    assert_eq!((first.part_a, first.part_b), (Part::Body, Some(Part::Body)));
    assert!(first.point_m.x.abs() < 0.5, "{first:?}");
    assert!(settled.peak_force_n > 0.0 && settled.peak_force_n >= first.peak_force_n);
    assert_eq!(w.impacts().len(), w.contacts().len());
}

#[test]
fn the_point_model_is_bit_for_bit_the_old_ball() {
    // The ball exactly as `World::new` built it before the quadrotor (no force events, no
    // parts), stepped side by side with today's world through a UAV–UAV and a ground contact.
    let s = settings();
    let balls = [(-3.0, 10.0, 30.0), (3.0, 10.0, 0.0), (20.0, 0.6, 0.0)];
    let uavs: Vec<UavBody> = balls
        .iter()
        .map(|&(x, z, _)| UavBody {
            position: DVec3::new(x, 0.0, z),
            radius_m: 0.5,
            mass_kg: 1.5,
        })
        .collect();
    let mut w = World::new(&s, 100.0, &uavs);
    let mut old = PhysicsWorld::new();
    old.gravity = Vec3::new(0.0, 0.0, -(s.gravity_mps2 as f32));
    old.integration_parameters.dt = s.dt_s as f32;
    old.integration_parameters.num_solver_iterations = s.solver_iterations as usize;
    old.integration_parameters.max_ccd_substeps = 0;
    let half = (100.0f64 * 1.5 + 100.0) as f32;
    let ground = old.insert_body(RigidBodyBuilder::fixed().translation(Vec3::new(0.0, 0.0, -1.0)));
    old.insert_collider(
        ColliderBuilder::cuboid(half, half, 1.0)
            .collision_groups(InteractionGroups::new(
                GROUP_GROUND,
                GROUP_UAV,
                InteractionTestMode::And,
            ))
            .user_data(Owner::Ground.encode())
            .build(),
        Some(ground),
    );
    let mut handles = Vec::new();
    for (i, u) in uavs.iter().enumerate() {
        let h = old.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(u.position.as_vec3())
                .lock_rotations()
                .ccd_enabled(false)
                .build(),
        );
        old.insert_collider(
            ColliderBuilder::ball(u.radius_m as f32)
                .mass(u.mass_kg as f32)
                .collision_groups(InteractionGroups::new(
                    GROUP_UAV,
                    GROUP_UAV | GROUP_GROUND | GROUP_SENSOR,
                    InteractionTestMode::And,
                ))
                .active_events(ActiveEvents::COLLISION_EVENTS)
                .user_data(Owner::Uav(i).encode())
                .build(),
            Some(h),
        );
        handles.push(h);
    }
    let mut contacts = 0;
    for k in 0..480 {
        for (i, &(_, _, fx)) in balls.iter().enumerate() {
            let f = DVec3::new(fx, 0.0, 1.5 * 9.81 * f64::from(u8::from(i < 2)));
            if k == 0 {
                w.set_force(i, f);
                old.bodies[handles[i]].add_force(f.as_vec3(), true);
            }
        }
        w.step();
        old.step_with_events(&(), &());
        contacts += w.contacts().len();
        for (i, h) in handles.iter().enumerate() {
            let a = w.uav_position(i).as_vec3();
            let b = old.bodies[*h].translation();
            assert_eq!(
                a.to_array().map(f32::to_bits),
                b.to_array().map(f32::to_bits),
                "{k} {i}"
            );
        }
    }
    assert!(contacts >= 2, "the run has its contacts: {contacts}");
}

#[test]
fn a_kicked_hover_returns_within_5_cm_in_8_s() {
    // The level start is an exact equilibrium (zero error); a 1 m/s kick sideways and 0.5 m/s
    // up at t = 0 shows the loops at work.
    for (name, af) in airframes() {
        let start = DVec3::new(0.0, 0.0, 10.0);
        let mut w = world(&[(af, start)]);
        w.set_velocity(0, DVec3::new(1.0, 0.0, 0.5));
        let mut p = pilot(af);
        let (mut peak, mut late) = (0.0f64, 0.0f64);
        for k in 0..(20 * 240) {
            drive(&mut w, 0, &mut p, Goal::Position(start), 0.0);
            w.step();
            let e = (w.uav_position(0) - start).length();
            peak = peak.max(e);
            if k >= 8 * 240 {
                late = late.max(e);
            }
        }
        eprintln!(
            "{name}: kicked hover peak {peak:.3} m, after 8 s {late:.2e} m, tilt max {:.2}°",
            p.max_tilt_rad.to_degrees()
        );
        assert!(late < 0.05, "{name}: {late}");
        assert!(p.max_tilt_rad < TILT_LIMIT_RAD);
    }
}

/// Two quadrotors of `af` flown head-on at 80 % of its top speed towards each other's start
/// (120 m apart, 10 m up), their velocity commands through ORCA when `orca` is given, kept
/// `margin_m` clear; returns the first contact's impact (if any), the closing speed then, and
/// the smallest hull gap over the flight.
fn head_on(af: Airframe, orca: Option<Orca>, margin_m: f64) -> (Option<Impact>, f64, f64) {
    let v = 0.8 * af.max_speed_mps;
    let (a, b) = (DVec3::new(-60.0, 0.0, 10.0), DVec3::new(60.0, 0.0, 10.0));
    let mut w = world(&[(af, a), (af, b)]);
    let mut pilots = [pilot(af), pilot(af)];
    let s = settings();
    let every = s.control_every();
    let (mut hit, mut closing, mut gap) = (None, 0.0, f64::INFINITY);
    let span = af.span_radius_m();
    for _ in 0..(20 * 240) {
        let states = [w.uav_quad_state(0), w.uav_quad_state(1)];
        for i in 0..2 {
            let toward = if i == 0 { DVec3::X } else { -DVec3::X };
            let mut cmd = toward * v;
            if let (Some(o), true) = (&orca, w.steps() % every == 0) {
                let agent = |k: usize| Agent {
                    position: states[k].position,
                    velocity: states[k].velocity,
                    radius_m: span + margin_m,
                };
                cmd = o.avoid(&agent(i), &[agent(1 - i)], cmd, af.max_speed_mps);
            }
            drive(&mut w, i, &mut pilots[i], Goal::Velocity(cmd), 0.0);
        }
        let before = (w.uav_velocity(0) - w.uav_velocity(1)).length();
        w.step();
        let d = w.uav_position(0).distance(w.uav_position(1)) - 2.0 * span;
        gap = gap.min(d);
        if hit.is_none() && w.contacts().contains(&Contact::UavUav(0, 1)) {
            hit = Some(w.impact(&Contact::UavUav(0, 1)));
            closing = before;
        }
    }
    (hit.flatten(), closing, gap)
}

#[test]
fn head_on_quadrotors_collide_without_avoidance_and_pass_apart_with_orca() {
    for (name, af) in airframes() {
        let (hit, closing, _) = head_on(af, None, 0.0);
        let impact = hit.unwrap_or_else(|| panic!("{name}: no collision without avoidance"));
        assert!(
            (impact.relative_speed_mps - closing).abs() < 0.1 * closing
                && closing > 1.5 * 0.8 * af.max_speed_mps,
            "{name}: impact at {} m/s, closing {closing} m/s",
            impact.relative_speed_mps
        );
        // ORCA as the mission runs it: at the controller rate, a 2 s horizon, half the 2 m
        // safety distance kept around each hull.
        let orca = Orca {
            time_horizon_s: 2.0,
            time_step_s: settings().control_every() as f64 * settings().dt_s,
        };
        let (hit, _, gap) = head_on(af, Some(orca), 1.0);
        eprintln!("{name}: with ORCA the hulls pass {gap:.3} m apart");
        assert!(hit.is_none(), "{name}: collided under ORCA");
        assert!(
            gap >= 2.0 * af.span_radius_m(),
            "{name}: gap {gap} m < two span radii"
        );
    }
}
