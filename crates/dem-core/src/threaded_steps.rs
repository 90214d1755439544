//! The frictionless velocity-Verlet steps of [`crate::Simulation::advance_to`] on one or
//! more threads, with the rods stored in space-filling order, bitwise the same as the
//! one-thread loop over the rods in their own order (docs/model.md, "Threads").
//!
//! At every rebuild of the neighbour list the rods are renumbered cell by cell (LAMMPS
//! `atom_modify sort`), so that each thread's block of rods is a slab of the box and the
//! rods a thread reads are mostly its own and in its cache. Each thread owns a block of rods
//! and computes the contacts of every listed pair with a rod in it (a pair across two blocks
//! is computed by both threads: the same numbers). A contact is computed for the pair
//! ordered by the rods' own indices, and each rod adds its contacts in the order of its
//! partners' own indices, which is the order of those pairs: every rod's force is the same
//! sum in the same order as in the one-thread loop, whatever the number of threads and the
//! storage order. The touching pairs do not depend on when the list is rebuilt (the skin
//! holds them all), so neither do the bits.
//!
//! A step reads the rods from one of two stores and writes its threads' blocks into the
//! other (on one thread it works in place), so a thread may start the next step's contacts
//! while another still reads the rods of this one: the threads meet at one spin barrier per
//! step, and five more at a rebuild.

use crate::cells::NeighbourList;
use crate::forces::{Model, PairContact, Reach};
use crate::inertia::Vec3;
use crate::integrator::{drift, drift_into, kick, kick_into};
use crate::tangential::Frictionless;
use crate::walls::planes;
use std::cell::UnsafeCell;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The state [`steps`] advances, rods in their own order.
pub(crate) struct State<'a> {
    pub list: &'a mut NeighbourList,
    pub x: &'a mut [Vec3],
    pub u: &'a mut [Vec3],
    pub v: &'a mut [Vec3],
    pub l: &'a mut [Vec3],
    pub f: &'a mut [Vec3],
    pub tau: &'a mut [Vec3],
}

/// Takes `n` steps of length `h` from time `start` on `threads` threads (the calling one
/// among them), the forces `f`, `tau` being those at `start`; afterwards they are those at
/// the end, as after the one-thread loop. The list is left in the sorted numbering: rebuild
/// it before using it with the rods' own.
pub(crate) fn steps(model: &Model, s: State, start: f64, h: f64, n: u64, threads: usize) {
    let rods = s.x.len();
    let mut stores = [Store::from(&s), Store::zeros(rods)];
    let [a, b] = &mut stores;
    let shared = Shared {
        list: Cell::new(s.list),
        sets: [a.rows(), b.rows()],
        lists: (0..threads).map(|_| Cell::new((Vec::new(), Vec::new()))).collect(),
        stale: [(); 2].map(|_| (0..threads).map(|_| AtomicBool::new(false)).collect()),
        barrier: SpinBarrier::new(threads),
    };
    let rod_block = |t: usize| t * rods / threads..(t + 1) * rods / threads;
    let last = std::thread::scope(|scope| {
        for t in 1..threads {
            let (shared, block) = (&shared, rod_block(t));
            scope.spawn(move || shared.run(model, t, block, start, h, n));
        }
        shared.run(model, 0, rod_block(0), start, h, n)
    });
    let store = &stores[last];
    for (k, &i) in store.id.iter().enumerate() {
        let i = i as usize;
        (s.x[i], s.u[i], s.v[i], s.l[i]) = (store.x[k], store.u[k], store.v[k], store.l[k]);
        (s.f[i], s.tau[i]) = (store.f[k], store.tau[k]);
    }
}

/// The rods' arrays in storage order, and each stored rod's own index.
struct Store {
    x: Vec<Vec3>,
    u: Vec<Vec3>,
    v: Vec<Vec3>,
    l: Vec<Vec3>,
    f: Vec<Vec3>,
    tau: Vec<Vec3>,
    id: Vec<u32>,
}

impl Store {
    fn from(s: &State) -> Store {
        let id = (0..s.x.len() as u32).collect();
        let (x, u, v, l) = (s.x.to_vec(), s.u.to_vec(), s.v.to_vec(), s.l.to_vec());
        Store { x, u, v, l, f: s.f.to_vec(), tau: s.tau.to_vec(), id }
    }

    fn zeros(n: usize) -> Store {
        let z = vec![Vec3::zeros(); n];
        Store { x: z.clone(), u: z.clone(), v: z.clone(), l: z.clone(), f: z.clone(), tau: z, id: vec![0; n] }
    }

    fn rows(&mut self) -> Set {
        let r = Rows::new;
        Set {
            x: r(&mut self.x),
            u: r(&mut self.u),
            v: r(&mut self.v),
            l: r(&mut self.l),
            f: r(&mut self.f),
            tau: r(&mut self.tau),
            id: Rows::new(&mut self.id),
        }
    }
}

/// The rows of one [`Store`].
struct Set {
    x: Rows<Vec3>,
    u: Rows<Vec3>,
    v: Rows<Vec3>,
    l: Rows<Vec3>,
    f: Rows<Vec3>,
    tau: Rows<Vec3>,
    id: Rows<u32>,
}

/// A value that the threads take turns on, each turn ended by a barrier.
struct Cell<T>(UnsafeCell<T>);

// SAFETY: the threads only access a `Cell` as its methods' contracts allow, which the
// barriers between the phases of `Shared::run` ensure.
unsafe impl<T: Send> Sync for Cell<T> {}

impl<T> Cell<T> {
    fn new(value: T) -> Cell<T> {
        Cell(UnsafeCell::new(value))
    }

    /// SAFETY: no thread may write the value until the next barrier.
    unsafe fn get(&self) -> &T {
        &*self.0.get()
    }

    /// SAFETY: no other thread may read or write the value until the next barrier.
    #[allow(clippy::mut_from_ref)]
    unsafe fn get_mut(&self) -> &mut T {
        &mut *self.0.get()
    }
}

/// A per-rod array that threads read whole or write in disjoint blocks between barriers.
struct Rows<T> {
    ptr: *mut T,
    len: usize,
}

// SAFETY: as for `Cell`: whole reads and block writes never overlap between two barriers.
unsafe impl<T: Send> Sync for Rows<T> {}

impl<T> Rows<T> {
    fn new(rows: &mut [T]) -> Rows<T> {
        Rows { ptr: rows.as_mut_ptr(), len: rows.len() }
    }

    /// SAFETY: no thread may write any row until the next barrier.
    unsafe fn all(&self) -> &[T] {
        std::slice::from_raw_parts(self.ptr, self.len)
    }

    /// SAFETY: no other thread may read or write these rows until the next barrier.
    #[allow(clippy::mut_from_ref)]
    unsafe fn block(&self, rods: &Range<usize>) -> &mut [T] {
        assert!(rods.end <= self.len);
        std::slice::from_raw_parts_mut(self.ptr.add(rods.start), rods.len())
    }
}

struct Shared<'a> {
    list: Cell<&'a mut NeighbourList>,
    /// Two stores: the rods at the start of a step and at its end (or in the order of a
    /// rebuild), taking turns.
    sets: [Set; 2],
    /// Each thread's part of a rebuilt list.
    lists: Vec<Cell<(Vec<u32>, Vec<usize>)>>,
    /// Whether each thread's rods have moved far enough for a rebuild of the list, for the
    /// even and the odd steps (a thread may set the next step's before another has read
    /// this one's).
    stale: [Vec<AtomicBool>; 2],
    barrier: SpinBarrier,
}

impl Shared<'_> {
    /// Thread `t`'s steps, its rods being `rods` (in storage order); returns the store that
    /// holds the rods at the end.
    fn run(&self, model: &Model, t: usize, rods: Range<usize>, start: f64, h: f64, n: u64) -> usize {
        let _poison = Poison(&self.barrier);
        let (inv_m, inv_i, g, half_len) =
            (1.0 / model.rod.mass, 1.0 / model.rod.i_perp, model.gravity, model.rod.half_length);
        let reach = model.reach();
        let (mut pairs, mut contacts, mut ends) = (Vec::new(), Vec::new(), Vec::new());
        // A chunk's forces and torques between the two half kicks they give (the rows `f`,
        // `tau` of the store hold those at the start and, after the last step, at the end).
        let (mut chunk_f, mut chunk_tau) = (vec![Vec3::zeros(); CHUNK], vec![Vec3::zeros(); CHUNK]);
        // Phase 1 for the chunk `c` of this thread's rods, whose forces and torques are `f`,
        // `tau`: half kick and drift; `moved`, or whether they moved far enough for a rebuild
        // of the list (which it reads).
        let begin_step = |set: &Set, c: &Range<usize>, f: &[Vec3], tau: &[Vec3], moved: bool| -> bool {
            // SAFETY: phase 1 writes only this thread's rows, and reads the list.
            unsafe {
                let (x, u, v, l) = (set.x.block(c), set.u.block(c), set.v.block(c), set.l.block(c));
                kick(v, l, f, tau, inv_m, &g, h / 2.0);
                drift(x, u, v, l, inv_i, h);
                moved || self.list.get().moved(c.start, x, u, half_len)
            }
        };
        // SAFETY: every phase below touches what its comment says, between barriers.
        unsafe {
            let mut now = self.rebuild(t, &rods, 0, &mut pairs);
            // Phase 1 of step 1, in place; then each step's phase 2 ends with the next one's
            // phase 1, chunk by chunk.
            let set = &self.sets[now];
            let mut moved = false;
            for c in chunks(&rods) {
                moved = begin_step(set, &c, set.f.block(&c), set.tau.block(&c), moved);
            }
            for k in 1..=n {
                let stale = &self.stale[k as usize % 2];
                stale[t].store(moved, Ordering::Relaxed);
                self.barrier.wait();
                if stale.iter().any(|s| s.load(Ordering::Relaxed)) {
                    now = self.rebuild(t, &rods, now, &mut pairs);
                }
                // Phase 2: each thread reads every rod from the store `now` and writes its own
                // rods' rows into `next`, which no thread reads before the next barrier. A
                // rod's contacts are added in the order of their pairs, then its walls'.
                let next = if self.lists.len() > 1 { 1 - now } else { now };
                let (set, to) = (&self.sets[now], &self.sets[next]);
                contacts_of(model, &reach, set, &rods, &pairs, &mut contacts, &mut ends);
                let walls = planes(&model.geometry, start + k as f64 * h);
                let mut pending = ends.iter().peekable();
                moved = false;
                for c in chunks(&rods) {
                    let (f, tau) = (&mut chunk_f[..c.len()], &mut chunk_tau[..c.len()]);
                    f.fill(Vec3::zeros());
                    tau.fill(Vec3::zeros());
                    let end = ((c.end - rods.start) as u64) << 32;
                    while let Some(&(key, m)) = pending.next_if(|e| e.0 < end) {
                        let row = (key >> 32) as usize - (c.start - rods.start);
                        add_end(&contacts[m as usize], c.start + row, &mut f[row], &mut tau[row], half_len);
                    }
                    if next == now {
                        let (x, u, v, l) = (to.x.block(&c), to.u.block(&c), to.v.block(&c), to.l.block(&c));
                        model.wall_forces(&mut Frictionless, c.start, &walls, x, u, v, l, f, tau, 0.0);
                        kick(v, l, f, tau, inv_m, &g, h / 2.0);
                        if k < n {
                            moved = begin_step(to, &c, f, tau, moved);
                        }
                    } else {
                        let (x, u, v, l) = (
                            &set.x.all()[c.clone()],
                            &set.u.all()[c.clone()],
                            &set.v.all()[c.clone()],
                            &set.l.all()[c.clone()],
                        );
                        model.wall_forces(&mut Frictionless, c.start, &walls, x, u, v, l, f, tau, 0.0);
                        let (x1, u1, v1, l1) = (to.x.block(&c), to.u.block(&c), to.v.block(&c), to.l.block(&c));
                        kick_into(v, l, f, tau, inv_m, &g, h / 2.0, v1, l1);
                        if k < n {
                            kick(v1, l1, f, tau, inv_m, &g, h / 2.0);
                            drift_into(x, u, v1, l1, inv_i, h, x1, u1);
                            moved = moved || self.list.get().moved(c.start, x1, u1, half_len);
                        } else {
                            x1.copy_from_slice(x);
                            u1.copy_from_slice(u);
                        }
                    }
                    if k == n {
                        to.f.block(&c).copy_from_slice(f);
                        to.tau.block(&c).copy_from_slice(tau);
                    }
                }
                now = next;
            }
            now
        }
    }

    /// Thread `t`'s part of a rebuild of the list from the store `from`, all threads at once:
    /// thread 0 bins the rods, each thread copies its block of the new (cell) order into the
    /// other store, which it returns, thread 0 records the new order, each thread finds its
    /// block's pairs, thread 0 joins them, and each thread keeps in `pairs` the listed pairs
    /// with a rod in its block `rods`, each as (i, j) with i's own index below j's. Both
    /// stores then hold the new own indices.
    ///
    /// SAFETY: called by every thread at the same point, when no thread writes the rows.
    unsafe fn rebuild(&self, t: usize, rods: &Range<usize>, from: usize, pairs: &mut Vec<(u32, u32)>) -> usize {
        let to = 1 - from;
        let (a, b) = (&self.sets[from], &self.sets[to]);
        if t == 0 {
            self.list.get_mut().bin(a.x.all());
        }
        self.barrier.wait();
        let order = &self.list.get().cell_order()[rods.clone()];
        for (rows_from, rows_to) in
            [(&a.x, &b.x), (&a.u, &b.u), (&a.v, &b.v), (&a.l, &b.l), (&a.f, &b.f), (&a.tau, &b.tau)]
        {
            let (old, new) = (rows_from.all(), rows_to.block(rods));
            for (new, &k) in new.iter_mut().zip(order) {
                *new = old[k as usize];
            }
        }
        let (old, new) = (a.id.all(), b.id.block(rods));
        for (new, &k) in new.iter_mut().zip(order) {
            *new = old[k as usize];
        }
        self.barrier.wait();
        if t == 0 {
            self.list.get_mut().renumbered(b.x.all(), b.u.all());
        }
        a.id.block(rods).copy_from_slice(&b.id.all()[rods.clone()]);
        self.barrier.wait();
        let (partners, ends) = self.lists[t].get_mut();
        partners.clear();
        ends.clear();
        self.list.get().bins().search(rods.clone(), b.x.all(), b.u.all(), partners, ends);
        self.barrier.wait();
        if t == 0 {
            let parts = self.lists.iter().map(|p| (&p.get().0[..], &p.get().1[..]));
            self.list.get_mut().assemble(parts);
        }
        self.barrier.wait();
        let (list, id) = (self.list.get(), b.id.all());
        pairs.clear();
        for a in 0..rods.end {
            for &b in list.partners(a) {
                if rods.contains(&a) || rods.contains(&(b as usize)) {
                    pairs.push(if id[a] < id[b as usize] { (a as u32, b) } else { (b, a as u32) });
                }
            }
        }
        to
    }
}

/// The contacts of `pairs` (i, j) (storage indices, own indices ascending) for the rods in
/// `set`, and each end of them in `rods` as (its row in `rods` << 32 | the other rod's own
/// index, the contact), sorted: each rod's contacts in the order of their partners' own
/// indices, which is the order of their pairs, as the one-thread loop adds them.
///
/// SAFETY: no thread may write `set` until the next barrier.
unsafe fn contacts_of(
    model: &Model,
    reach: &Reach,
    set: &Set,
    rods: &Range<usize>,
    pairs: &[(u32, u32)],
    contacts: &mut Vec<PairContact>,
    ends: &mut Vec<(u64, u32)>,
) {
    let (x, u, v, l, id) = (set.x.all(), set.u.all(), set.v.all(), set.l.all(), set.id.all());
    contacts.clear();
    ends.clear();
    for &(i, j) in pairs {
        let (i, j) = (i as usize, j as usize);
        if let Some(c) = model.pair_contact(reach, i, j, x, u, v, l) {
            for (end, other) in [(i, j), (j, i)] {
                if rods.contains(&end) {
                    ends.push((((end - rods.start) as u64) << 32 | id[other] as u64, contacts.len() as u32));
                }
            }
            contacts.push(c);
        }
    }
    ends.sort_unstable_by_key(|e| e.0);
}

/// Rods per chunk of the per-rod passes (a step's contacts, walls and half kick, and the next
/// step's half kick, drift and staleness): a chunk's six rows (18 kB) stay in the L1 cache
/// from one pass to the next, instead of each pass streaming a whole block from memory.
const CHUNK: usize = 128;

/// `rods` in consecutive chunks of [`CHUNK`].
fn chunks(rods: &Range<usize>) -> impl Iterator<Item = Range<usize>> + '_ {
    rods.clone().step_by(CHUNK).map(|c| c..(c + CHUNK).min(rods.end))
}

/// Adds contact `c`'s normal force and torque on its rod `rod` (storage index) to that
/// rod's `f` and `tau`, as [`PairContact::apply`] does.
#[inline(always)]
fn add_end(c: &PairContact, rod: usize, f: &mut Vec3, tau: &mut Vec3, h: f64) {
    if c.i as usize == rod {
        *f -= c.fj;
        if h > 0.0 {
            *tau -= c.ai.cross(&c.fj);
        }
    } else {
        *f += c.fj;
        if h > 0.0 {
            *tau += c.aj.cross(&c.fj);
        }
    }
}

/// A barrier that spins (the steps between two are tens of microseconds, shorter than a
/// sleeping thread takes to wake), yielding the core after a few hundred spins, and that
/// panics in every waiting thread when one thread panicked.
struct SpinBarrier {
    threads: usize,
    arrived: AtomicUsize,
    generation: AtomicUsize,
    poisoned: AtomicBool,
}

impl SpinBarrier {
    fn new(threads: usize) -> SpinBarrier {
        SpinBarrier {
            threads,
            arrived: AtomicUsize::new(0),
            generation: AtomicUsize::new(0),
            poisoned: AtomicBool::new(false),
        }
    }

    /// Returns when all threads have called it; what each wrote before is then visible to all.
    fn wait(&self) {
        let generation = self.generation.load(Ordering::Acquire);
        if self.arrived.fetch_add(1, Ordering::AcqRel) + 1 == self.threads {
            self.arrived.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
            return;
        }
        let mut spins = 0u32;
        while self.generation.load(Ordering::Acquire) == generation {
            assert!(!self.poisoned.load(Ordering::Relaxed), "another simulation thread panicked");
            if spins < 256 {
                std::hint::spin_loop();
                spins += 1;
            } else {
                std::thread::yield_now();
            }
        }
    }
}

/// Poisons the barrier when its thread unwinds, so that the others do not wait for it forever.
struct Poison<'a>(&'a SpinBarrier);

impl Drop for Poison<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.poisoned.store(true, Ordering::Relaxed);
        }
    }
}
