//! Frame streams: render an iterator of snapshots in parallel and hand the frames back in
//! order, holding at most one batch in memory, so that `vipgran run` can feed 10,000 frames
//! straight into the analysis.

use crate::frame::{Frame, Pixel};
use crate::renderer::Renderer;
use config::Snapshot;
use rayon::prelude::*;
use std::borrow::Borrow;
use std::collections::VecDeque;
use std::marker::PhantomData;

/// An iterator of `(frame_index, frame)`, rendered in batches on rayon's thread pool.
pub struct Stream<R, I, P> {
    renderer: R,
    input: I,
    batch: usize,
    ready: VecDeque<(u64, Frame<P>)>,
    pixel: PhantomData<P>,
}

/// Renders `(frame_index, snapshot)` pairs as 8-bit frames, in order, in parallel batches
/// of twice the thread count. `renderer` may be a `Renderer`, a `&Renderer` or an
/// `Arc<Renderer>`.
pub fn stream<R, I>(renderer: R, frames: I) -> Stream<R, I::IntoIter, u8>
where
    R: Borrow<Renderer> + Sync,
    I: IntoIterator<Item = (u64, Snapshot)>,
{
    Stream::new(renderer, frames.into_iter())
}

/// As [`stream`], with 16-bit frames.
pub fn stream_u16<R, I>(renderer: R, frames: I) -> Stream<R, I::IntoIter, u16>
where
    R: Borrow<Renderer> + Sync,
    I: IntoIterator<Item = (u64, Snapshot)>,
{
    Stream::new(renderer, frames.into_iter())
}

impl<R, I, P> Stream<R, I, P>
where
    R: Borrow<Renderer> + Sync,
    I: Iterator<Item = (u64, Snapshot)>,
    P: Pixel,
{
    fn new(renderer: R, input: I) -> Self {
        let batch = 2 * rayon::current_num_threads();
        Stream { renderer, input, batch, ready: VecDeque::new(), pixel: PhantomData }
    }

    /// Sets how many frames are rendered (and held) at once; at least 1.
    pub fn with_batch(mut self, frames: usize) -> Self {
        self.batch = frames.max(1);
        self
    }
}

impl<R, I, P> Iterator for Stream<R, I, P>
where
    R: Borrow<Renderer> + Sync,
    I: Iterator<Item = (u64, Snapshot)>,
    P: Pixel,
{
    type Item = (u64, Frame<P>);

    fn next(&mut self) -> Option<Self::Item> {
        if self.ready.is_empty() {
            let batch: Vec<(u64, Snapshot)> = self.input.by_ref().take(self.batch).collect();
            let renderer = self.renderer.borrow();
            let frames: Vec<(u64, Frame<P>)> =
                batch.into_par_iter().map(|(k, snap)| (k, renderer.render_as::<P>(&snap, k))).collect();
            self.ready.extend(frames);
        }
        self.ready.pop_front()
    }
}
