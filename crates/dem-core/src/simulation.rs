//! The simulation loop: a rod ensemble in the vibrated box, stepped in frames.

use crate::cells::NeighbourList;
use crate::forces::Model;
use crate::inertia::Vec3;
use crate::integrator::{drift, kick, normalise};
use crate::placement::initial_state;
use crate::tangential_history::TangentialHistory;
use crate::threaded_steps::{self, State};
use crate::timestep::{contact_time, reference_speed, MIN_STEPS_PER_CONTACT, WARN_STEPS_PER_CONTACT};
use crate::DemError;

/// Neighbour-list skin as a fraction of the rod diameter.
const SKIN_PER_DIAMETER: f64 = 0.3;

/// Values per rod in [`Checkpoint::state`]: centre, velocity, axis, angular momentum.
pub const STATE_PER_ROD: usize = 12;

/// A full-precision image of a run between two frames, from which [`Simulation::restore`]
/// continues bitwise as if never interrupted; `state` holds per rod x (m), v (m/s), axis u
/// and angular momentum L (kg m²/s): [`STATE_PER_ROD`] values; with friction the tangential
/// springs follow ([`TangentialHistory::to_state`]).
pub use config::Checkpoint;

/// A running DEM simulation of Hertzian spherocylinders (docs/model.md, "Physics", "Friction").
#[derive(Debug, Clone)]
pub struct Simulation {
    model: Model,
    list: NeighbourList,
    dt: f64,
    contact_time: f64,
    /// Time of frame 0: the end of the warm-up.
    t0: f64,
    fps: f64,
    time: f64,
    steps: u64,
    frames_done: u64,
    x: Vec<Vec3>,
    v: Vec<Vec3>,
    u: Vec<Vec3>,
    l: Vec<Vec3>,
    f: Vec<Vec3>,
    tau: Vec<Vec3>,
    /// The contacts' tangential springs at the last step (empty without friction).
    history: TangentialHistory,
    /// Elastic energy of the contacts at the last force evaluation.
    elastic: f64,
    /// Threads that take the frictionless steps ([`Simulation::set_threads`]).
    threads: usize,
}

impl Simulation {
    /// A simulation at t = 0 in the configured initial state (explicit or random placement);
    /// refuses a time step too long to resolve a contact ([`check_time_step`]).
    pub fn new(cfg: &config::Config) -> Result<Simulation, DemError> {
        check_time_step(cfg)?;
        let model = Model::from_config(cfg);
        let s = initial_state(cfg, &model.rod)?;
        let l = s.u.iter().zip(&s.w).map(|(u, w)| model.rod.angular_momentum(u, w)).collect();
        Ok(Simulation::assemble(cfg, model, 0.0, 0, 0, s.x, s.v, s.u, l, TangentialHistory::default()))
    }

    /// Continues a run of `cfg` from `checkpoint`.
    pub fn restore(cfg: &config::Config, checkpoint: &Checkpoint) -> Result<Simulation, DemError> {
        check_time_step(cfg)?;
        let n = cfg.particles.count;
        let model = Model::from_config(cfg);
        let st = &checkpoint.state;
        let rods = n * STATE_PER_ROD;
        let found = st.len();
        let history = match model.friction {
            None if found == rods => TangentialHistory::default(),
            None => return Err(DemError::Checkpoint { expected: rods, found }),
            Some(_) => st
                .get(rods..)
                .and_then(TangentialHistory::from_state)
                .ok_or(DemError::CheckpointSprings { rods, found })?,
        };
        let get = |i: usize, k: usize| Vec3::new(st[i * 12 + k], st[i * 12 + k + 1], st[i * 12 + k + 2]);
        let x = (0..n).map(|i| get(i, 0)).collect();
        let v = (0..n).map(|i| get(i, 3)).collect();
        let u = (0..n).map(|i| get(i, 6)).collect();
        let l = (0..n).map(|i| get(i, 9)).collect();
        let c = checkpoint;
        Ok(Simulation::assemble(cfg, model, c.time, c.steps, c.frames_done, x, v, u, l, history))
    }

    #[allow(clippy::too_many_arguments)]
    fn assemble(
        cfg: &config::Config,
        model: Model,
        time: f64,
        steps: u64,
        frames_done: u64,
        x: Vec<Vec3>,
        v: Vec<Vec3>,
        u: Vec<Vec3>,
        l: Vec<Vec3>,
        history: TangentialHistory,
    ) -> Simulation {
        let (dt, contact_time) = time_step(cfg, &model);
        let d = cfg.particles.diameter_mm * 1e-3;
        let n = x.len();
        let mut sim = Simulation {
            list: NeighbourList::new(cfg.particles.length_mm * 1e-3, d, SKIN_PER_DIAMETER * d),
            model,
            dt,
            contact_time,
            t0: cfg.run.warmup_periods as f64 / cfg.pistons.frequency_hz,
            fps: cfg.run.fps,
            time,
            steps,
            frames_done,
            x,
            v,
            u,
            l,
            f: vec![Vec3::zeros(); n],
            tau: vec![Vec3::zeros(); n],
            history,
            elastic: 0.0,
            threads: 1,
        };
        sim.refresh();
        sim
    }

    /// Rebuilds the neighbour list and recomputes the forces from the state alone (the
    /// tangential springs as they are, not advanced); done at the end of every
    /// [`Simulation::advance_to`], so a checkpoint there resumes bitwise.
    fn refresh(&mut self) {
        self.list.rebuild(&self.x, &self.u);
        self.compute_forces(self.time, 0.0);
    }

    /// The forces at time `t`, the tangential springs advanced by `dt` (not kept).
    fn compute_forces(&mut self, t: f64, dt: f64) {
        let (x, u, v, l) = (&self.x, &self.u, &self.v, &self.l);
        let (f, tau, history) = (&mut self.f, &mut self.tau, &mut self.history);
        self.elastic = self.model.forces(&self.list, t, x, u, v, l, f, tau, history, dt);
    }

    /// The nominal time step (s): `run.dt_us`, or t_c / `run.dt_divisor` with "auto".
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The shortest Hertz contact time t_c (rod–rod and rod–wall) at the reference impact
    /// speed max(1 m/s, 2·2πfA), see [`crate::timestep`].
    pub fn contact_time(&self) -> f64 {
        self.contact_time
    }

    /// Seconds since the start of the warm-up.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Integration steps taken since t = 0.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of rods.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether the simulation holds no rod.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Frames reached since the warm-up, frame 0 included.
    pub fn frames_done(&self) -> u64 {
        self.frames_done
    }

    /// Time of frame k: warmup_periods/f + k/fps (computed, not accumulated).
    pub fn frame_time(&self, k: u64) -> f64 {
        self.t0 + k as f64 / self.fps
    }

    /// Runs the `warmup_periods` whole periods; the state is then frame 0.
    pub fn warm_up(&mut self) {
        if self.frames_done == 0 {
            self.advance_to(self.t0);
            self.frames_done = 1;
        }
    }

    /// Advances to the next frame time (warming up first if that has not been done).
    pub fn advance_frame(&mut self) {
        self.warm_up();
        self.advance_to(self.frame_time(self.frames_done));
        self.frames_done += 1;
    }

    /// Advances to time `target` in n = ⌈(target - t)/dt⌉ equal steps, so that it lands on
    /// `target` exactly; then renormalises the axes and refreshes the neighbour list and forces.
    pub fn advance_to(&mut self, target: f64) {
        let span = target - self.time;
        if span <= 0.0 {
            return;
        }
        let n = (span / self.dt).ceil().max(1.0) as u64;
        let h = span / n as f64;
        let start = self.time;
        let sorted = self.threads > 1 || self.x.len() >= Simulation::THREADED_FROM;
        if sorted && self.model.friction.is_none() {
            let s = &mut *self;
            let (list, x, u, v, l, f, tau) =
                (&mut s.list, &mut s.x, &mut s.u, &mut s.v, &mut s.l, &mut s.f, &mut s.tau);
            let state = State { list, x, u, v, l, f, tau };
            threaded_steps::steps(&s.model, state, start, h, n, s.threads);
        } else {
            self.serial_steps(start, h, n);
        }
        self.steps += n;
        self.time = target;
        normalise(&mut self.u);
        self.refresh();
    }

    /// Rods at or above which [`Simulation::threads_for`] takes more than one thread, and
    /// from which the frictionless steps store the rods in cell order even on one thread
    /// (the neighbours' state then comes from the cache, not from memory).
    pub const THREADED_FROM: usize = 2000;

    /// The threads worth taking for `rods` rods on `cores` cores: one below
    /// [`Simulation::THREADED_FROM`] rods (where waiting at the barriers costs more than the
    /// second thread gains), else all of them.
    pub fn threads_for(rods: usize, cores: usize) -> usize {
        if rods < Simulation::THREADED_FROM {
            1
        } else {
            cores.max(1)
        }
    }

    /// Takes the frictionless steps on `threads` threads (at least 1; friction always steps
    /// on one): the trajectory is bitwise the same for any number, and the same as the
    /// one-thread loop over the rods in their own order (docs/model.md, "Threads").
    pub fn set_threads(&mut self, threads: usize) {
        self.threads = threads.clamp(1, self.x.len().max(1));
    }

    /// The threads that take the steps: those set, or one with friction.
    pub fn threads(&self) -> usize {
        if self.model.friction.is_some() {
            1
        } else {
            self.threads
        }
    }

    /// `n` steps of `h` from `start` on this thread.
    fn serial_steps(&mut self, start: f64, h: f64, n: u64) {
        let m = &self.model;
        let (inv_m, inv_i, g, half_len) = (1.0 / m.rod.mass, 1.0 / m.rod.i_perp, m.gravity, m.rod.half_length);
        for k in 1..=n {
            kick(&mut self.v, &mut self.l, &self.f, &self.tau, inv_m, &g, h / 2.0);
            drift(&mut self.x, &mut self.u, &self.v, &self.l, inv_i, h);
            if self.list.is_stale(&self.x, &self.u, half_len) {
                self.list.rebuild(&self.x, &self.u);
            }
            self.compute_forces(start + k as f64 * h, h);
            self.history.commit();
            kick(&mut self.v, &mut self.l, &self.f, &self.tau, inv_m, &g, h / 2.0);
        }
    }

    /// The first rod that has left the box (its centre farther outside a wall than its own
    /// length, or not finite), with its centre in m: the integration has become unstable.
    pub fn escaped(&self) -> Option<(usize, [f64; 3])> {
        let g = &self.model.geometry;
        let margin = 2.0 * self.model.rod.half_length + self.model.rod.radius;
        let half = [g.gap_m / 2.0 + g.amplitude_m, g.half_y_m, g.half_z_m];
        self.x
            .iter()
            .position(|x| (0..3).any(|k| x[k].abs().partial_cmp(&(half[k] + margin)) != Some(std::cmp::Ordering::Less)))
            .map(|i| (i, [self.x[i].x, self.x[i].y, self.x[i].z]))
    }

    /// The current state as a frame.
    pub fn snapshot(&self) -> config::Snapshot {
        let arr = |v: &Vec3| [v.x, v.y, v.z];
        config::Snapshot {
            time: self.time,
            piston_x: self.model.geometry.pistons(self.time).0,
            position: self.x.iter().map(arr).collect(),
            axis: self.u.iter().map(arr).collect(),
            velocity: self.v.iter().map(arr).collect(),
            angular_velocity: self.u.iter().zip(&self.l).map(|(u, l)| arr(&self.model.rod.omega(u, l))).collect(),
        }
    }

    /// A full-precision image of the run, to continue with [`Simulation::restore`].
    pub fn checkpoint(&self) -> Checkpoint {
        let mut state = Vec::with_capacity(self.x.len() * STATE_PER_ROD);
        for i in 0..self.x.len() {
            for a in [&self.x[i], &self.v[i], &self.u[i], &self.l[i]] {
                state.extend_from_slice(a.as_slice());
            }
        }
        if self.model.friction.is_some() {
            self.history.to_state(&mut state);
        }
        Checkpoint { time: self.time, steps: self.steps, frames_done: self.frames_done, state }
    }

    /// Kinetic energies (translational Σ½mv², rotational Σ½L·ω), J.
    pub fn kinetic_energy(&self) -> (f64, f64) {
        let rod = &self.model.rod;
        let t = self.v.iter().map(|v| 0.5 * rod.mass * v.norm_squared()).sum();
        let r = self.u.iter().zip(&self.l).map(|(u, l)| 0.5 * l.dot(&rod.omega(u, l))).sum();
        (t, r)
    }

    /// Elastic (Hertz) energy stored in the contacts now, J: Σ(8/15)·Y*·sqrt(R*)·δ^(5/2).
    pub fn elastic_energy(&self) -> f64 {
        self.elastic
    }

    /// Total linear momentum Σmv and angular momentum about the origin Σ(x × mv + L).
    pub fn momentum(&self) -> ([f64; 3], [f64; 3]) {
        let m = self.model.rod.mass;
        let p: Vec3 = self.v.iter().map(|v| v * m).sum();
        let l: Vec3 = self.x.iter().zip(&self.v).zip(&self.l).map(|((x, v), l)| x.cross(&(v * m)) + l).sum();
        ([p.x, p.y, p.z], [l.x, l.y, l.z])
    }

    /// The rod's shape, mass and inertia.
    pub fn rod(&self) -> &crate::Rod {
        &self.model.rod
    }

    /// Number of pairs in the neighbour list.
    pub fn listed_pairs(&self) -> usize {
        self.list.len()
    }

    /// Contacts holding a tangential spring now (rod–rod, rod–wall end caps); (0, 0) without
    /// friction.
    pub fn tangential_contacts(&self) -> (usize, usize) {
        self.history.contacts()
    }
}

/// The time step and the shortest Hertz contact time t_c (rod–rod and rod–wall) of `cfg`, s.
fn time_step(cfg: &config::Config, model: &Model) -> (f64, f64) {
    let speed = reference_speed(cfg);
    let t_c = model.rod_wall.iter().map(|h| contact_time(h, speed)).fold(contact_time(&model.rod_rod, speed), f64::min);
    let dt = match cfg.run.dt_us {
        config::Auto::Auto => t_c / cfg.run.dt_divisor,
        config::Auto::Value(us) => us * 1e-6,
    };
    (dt, t_c)
}

/// Checks `run.dt_us` against the contact time t_c: an error when a contact would take fewer
/// than [`MIN_STEPS_PER_CONTACT`] steps (the rods then pass through each other and the walls
/// and the run blows up), a warning (`Some`) below [`WARN_STEPS_PER_CONTACT`].
pub fn check_time_step(cfg: &config::Config) -> Result<Option<String>, DemError> {
    let (dt, t_c) = time_step(cfg, &Model::from_config(cfg));
    let steps = t_c / dt;
    let (dt_us, t_c_us) = (dt * 1e6, t_c * 1e6);
    if steps < MIN_STEPS_PER_CONTACT {
        return Err(DemError::TimeStep { dt_us, t_c_us, steps, max_us: t_c_us / MIN_STEPS_PER_CONTACT });
    }
    Ok((steps < WARN_STEPS_PER_CONTACT).then(|| {
        format!(
            "`run.dt_us`: {dt_us:.3} µs resolves the Hertz contact time t_c = {t_c_us:.1} µs in only {steps:.1} \
             steps (t_c/{WARN_STEPS_PER_CONTACT} = {:.2} µs or less is accurate; \"auto\" takes t_c/run.dt_divisor)",
            t_c_us / WARN_STEPS_PER_CONTACT
        )
    }))
}
