//! The frictionless velocity-Verlet steps of [`crate::Simulation::advance_to`] on one or
//! more threads, with the rods stored in space-filling order, bitwise the same as the
//! one-thread loop over the rods in their own order (docs/model.md, "Threads").
//!
//! At every rebuild of the neighbour list the rods are renumbered cell by cell (LAMMPS
//! `atom_modify sort`), so that each thread's block of rods is a slab of the box and the
//! rods a thread reads are mostly its own and in its cache. Each thread owns a block of rods
//! for everything done per rod (kicks, drift, staleness, walls) and a block of the list,
//! balanced by pairs, for the pair contacts. A contact is computed for the pair ordered by
//! the rods' own indices, and each thread adds the contacts of its rods sorted by that pair,
//! so every rod's force is the same sum in the same order as in the one-thread loop, whatever
//! the number of threads and the storage order. The touching pairs do not depend on when the
//! list is rebuilt (the skin holds them all), so neither do the bits. The threads meet at spin
//! barriers: two per step, five more at a rebuild.

use crate::cells::NeighbourList;
use crate::forces::{Model, PairContact};
use crate::inertia::Vec3;
use crate::integrator::{drift, kick};
use crate::tangential::Frictionless;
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
        current: Cell::new(0),
        contacts: (0..threads).map(|_| Cell::new(Vec::new())).collect(),
        lists: (0..threads).map(|_| Cell::new((Vec::new(), Vec::new()))).collect(),
        stale: (0..threads).map(|_| AtomicBool::new(false)).collect(),
        pair_blocks: Cell::new(Vec::new()),
        barrier: SpinBarrier::new(threads),
    };
    let rod_block = |t: usize| t * rods / threads..(t + 1) * rods / threads;
    std::thread::scope(|scope| {
        for t in 1..threads {
            let (shared, block) = (&shared, rod_block(t));
            scope.spawn(move || shared.run(model, t, block, start, h, n));
        }
        shared.run(model, 0, rod_block(0), start, h, n);
    });
    // SAFETY: the threads have ended.
    let current = unsafe { *shared.current.get() };
    let store = &stores[current];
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

/// A contact with its pair of own indices (i << 32 | j), by which it is added.
type Keyed = (u64, PairContact);

struct Shared<'a> {
    list: Cell<&'a mut NeighbourList>,
    /// Two stores: the rods in the current order, and room for the next.
    sets: [Set; 2],
    current: Cell<usize>,
    /// Each thread's contacts of the step, and its part of a rebuilt list.
    contacts: Vec<Cell<Vec<Keyed>>>,
    lists: Vec<Cell<(Vec<u32>, Vec<usize>)>>,
    /// Whether each thread's rods have moved far enough for a rebuild of the list.
    stale: Vec<AtomicBool>,
    /// The first rod of each thread's block of the list, and the rod count at the end.
    pair_blocks: Cell<Vec<usize>>,
    barrier: SpinBarrier,
}

impl Shared<'_> {
    /// Thread `t`'s steps, its rods being `rods` (in storage order).
    fn run(&self, model: &Model, t: usize, rods: Range<usize>, start: f64, h: f64, n: u64) {
        let _poison = Poison(&self.barrier);
        let (inv_m, inv_i, g, half_len) =
            (1.0 / model.rod.mass, 1.0 / model.rod.i_perp, model.gravity, model.rod.half_length);
        let reach = model.reach();
        let mut own: Vec<Keyed> = Vec::new();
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
            self.rebuild(t, &rods);
            // Phase 1 of step 1; then each step's phase 3 is fused with the next one's phase
            // 1, chunk by chunk.
            let set = self.set();
            let mut moved = false;
            for c in chunks(&rods) {
                moved = begin_step(set, &c, set.f.block(&c), set.tau.block(&c), moved);
            }
            for k in 1..=n {
                self.stale[t].store(moved, Ordering::Relaxed);
                self.barrier.wait();
                // Phase 2: the rows are only read, each thread writes its contacts.
                if self.stale.iter().any(|s| s.load(Ordering::Relaxed)) {
                    self.rebuild(t, &rods);
                }
                let set = self.set();
                let (x, u, v, l, id) = (set.x.all(), set.u.all(), set.v.all(), set.l.all(), set.id.all());
                let (list, blocks) = (self.list.get(), self.pair_blocks.get());
                let contacts = self.contacts[t].get_mut();
                contacts.clear();
                for a in blocks[t]..blocks[t + 1] {
                    for &b in list.partners(a) {
                        let b = b as usize;
                        let (i, j) = if id[a] < id[b] { (a, b) } else { (b, a) };
                        if let Some(c) = model.pair_contact(&reach, i, j, x, u, v, l) {
                            contacts.push(((id[i] as u64) << 32 | id[j] as u64, c));
                        }
                    }
                }
                self.barrier.wait();
                // Phase 3 and the next step's phase 1, chunk by chunk: each thread writes only
                // its rods' rows and reads every thread's contacts, which no thread writes
                // before the next phase 2. A rod's contacts are added in the order of their
                // pairs, then its walls'.
                own.clear();
                for c in &self.contacts {
                    let touches = |c: &&Keyed| rods.contains(&(c.1.i as usize)) || rods.contains(&(c.1.j as usize));
                    own.extend(c.get().iter().filter(touches));
                }
                own.sort_unstable_by_key(|c| c.0);
                let time = start + k as f64 * h;
                moved = false;
                for c in chunks(&rods) {
                    let (x, u, v, l) = (set.x.block(&c), set.u.block(&c), set.v.block(&c), set.l.block(&c));
                    let (f, tau) = (&mut chunk_f[..c.len()], &mut chunk_tau[..c.len()]);
                    f.fill(Vec3::zeros());
                    tau.fill(Vec3::zeros());
                    for (_, contact) in &own {
                        add_own(contact, &c, f, tau, half_len);
                    }
                    model.wall_forces(&mut Frictionless, c.start, time, x, u, v, l, f, tau, 0.0);
                    kick(v, l, f, tau, inv_m, &g, h / 2.0);
                    if k < n {
                        moved = begin_step(set, &c, f, tau, moved);
                    } else {
                        set.f.block(&c).copy_from_slice(f);
                        set.tau.block(&c).copy_from_slice(tau);
                    }
                }
            }
        }
    }

    /// The current store's rows.
    ///
    /// SAFETY: not while thread 0 switches stores in [`Shared::rebuild`].
    unsafe fn set(&self) -> &Set {
        &self.sets[*self.current.get()]
    }

    /// Thread `t`'s part of a rebuild of the list, all threads at once: thread 0 bins the
    /// rods, each thread copies its block of the new (cell) order into the other store,
    /// thread 0 switches to it, each thread finds its block's pairs, and thread 0 joins them
    /// and splits the list by pairs.
    ///
    /// SAFETY: called by every thread at the same point, when no thread writes the rows.
    unsafe fn rebuild(&self, t: usize, rods: &Range<usize>) {
        let (from, to) = (*self.current.get(), 1 - *self.current.get());
        if t == 0 {
            let set = &self.sets[from];
            self.list.get_mut().bin(set.x.all());
        }
        self.barrier.wait();
        let order = &self.list.get().cell_order()[rods.clone()];
        let (a, b) = (&self.sets[from], &self.sets[to]);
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
            *self.current.get_mut() = to;
            self.list.get_mut().renumbered(b.x.all(), b.u.all());
        }
        self.barrier.wait();
        let (partners, ends) = self.lists[t].get_mut();
        partners.clear();
        ends.clear();
        let (x, u) = (self.sets[to].x.all(), self.sets[to].u.all());
        self.list.get().bins().search(rods.clone(), x, u, partners, ends);
        self.barrier.wait();
        if t == 0 {
            let parts = self.lists.iter().map(|p| (&p.get().0[..], &p.get().1[..]));
            self.list.get_mut().assemble(parts);
            self.split_pairs();
        }
        self.barrier.wait();
    }

    /// Splits the list into one block of consecutive rods per thread with about as many
    /// pairs each.
    ///
    /// SAFETY: only while no other thread reads the list or the blocks.
    unsafe fn split_pairs(&self) {
        let (list, threads) = (self.list.get(), self.lists.len());
        let rods = self.sets[0].x.len;
        let total = list.pairs_before(rods);
        let blocks = self.pair_blocks.get_mut();
        blocks.clear();
        let mut i = 0;
        for t in 0..threads {
            let target = t * total / threads;
            while i < rods && list.pairs_before(i) < target {
                i += 1;
            }
            blocks.push(i);
        }
        blocks.push(rods);
    }
}

/// Rods per chunk of the per-rod passes (a step's contacts, walls and half kick, and the next
/// step's half kick, drift and staleness): a chunk's six rows (18 kB) stay in the L1 cache
/// from one pass to the next, instead of each pass streaming a whole block from memory.
const CHUNK: usize = 128;

/// `rods` in consecutive chunks of [`CHUNK`].
fn chunks(rods: &Range<usize>) -> impl Iterator<Item = Range<usize>> + '_ {
    rods.clone().step_by(CHUNK).map(|c| c..(c + CHUNK).min(rods.end))
}

/// Adds contact `c`'s normal force and torques to whichever of its two rods lie in `rods`
/// (`f`, `tau` being their rows), as [`PairContact::apply`] does for both.
#[inline(always)]
fn add_own(c: &PairContact, rods: &Range<usize>, f: &mut [Vec3], tau: &mut [Vec3], h: f64) {
    let (i, j) = (c.i as usize, c.j as usize);
    if rods.contains(&i) {
        f[i - rods.start] -= c.fj;
        if h > 0.0 {
            tau[i - rods.start] -= c.ai.cross(&c.fj);
        }
    }
    if rods.contains(&j) {
        f[j - rods.start] += c.fj;
        if h > 0.0 {
            tau[j - rods.start] += c.aj.cross(&c.fj);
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
