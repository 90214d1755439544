//! The one way frames stream through vipgran: items taken from an iterator in batches of a
//! fixed size, each batch processed in parallel and handed on whole, in order, so that memory
//! holds one batch whatever the frame count (rendering, reading footage, `vipgran run`).

use anyhow::Result;
use config::Snapshot;
use rayon::prelude::*;
use render::{Frame, Renderer};

/// Frames per batch: enough to keep every thread busy on frames or pairs of frames.
pub fn batch_len() -> usize {
    2 * rayon::current_num_threads() + 1
}

/// Consecutive batches of up to `size` items of `items`; the first failed item ends the
/// stream with its error.
pub fn batches<T, I>(items: I, size: usize) -> impl Iterator<Item = Result<Vec<T>>>
where
    I: IntoIterator<Item = Result<T>>,
{
    let mut items = items.into_iter();
    let size = size.max(1);
    let mut failed = false;
    std::iter::from_fn(move || {
        if failed {
            return None;
        }
        let mut batch = Vec::with_capacity(size);
        for item in items.by_ref().take(size) {
            match item {
                Ok(t) => batch.push(t),
                Err(e) => {
                    failed = true;
                    return Some(Err(e));
                }
            }
        }
        (!batch.is_empty()).then_some(Ok(batch))
    })
}

/// A rendered frame: its index, the snapshot it shows and one image per renderer.
pub type Rendered<P = u8> = (usize, Snapshot, Vec<Frame<P>>);

/// `(frame index, snapshot)` items rendered by every renderer as `P` (u8 or u16) frames, a
/// batch at a time in parallel over frames and views, in order.
pub fn rendered_batches<'a, P, I>(
    snapshots: I,
    renderers: &'a [Renderer],
) -> impl Iterator<Item = Result<Vec<Rendered<P>>>> + 'a
where
    P: render::Pixel,
    I: IntoIterator<Item = Result<(usize, Snapshot)>>,
    I: 'a,
{
    batches(snapshots, batch_len()).map(move |batch| {
        Ok(batch?
            .into_par_iter()
            .map(|(k, s)| {
                let frames = renderers.par_iter().map(|r| r.render_as::<P>(&s, k as u64)).collect();
                (k, s, frames)
            })
            .collect())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batches_keep_order_and_size_and_stop_at_the_first_error() {
        let ok: Vec<Vec<i32>> = batches((0..7).map(Ok), 3).collect::<Result<_>>().unwrap();
        assert_eq!(ok, vec![vec![0, 1, 2], vec![3, 4, 5], vec![6]]);
        let items = (0..7).map(|k| if k == 4 { Err(anyhow::anyhow!("frame 4 is bad")) } else { Ok(k) });
        let got: Vec<Result<Vec<i32>>> = batches(items, 3).collect();
        assert_eq!(got.len(), 2, "one good batch, then the error, then nothing");
        assert_eq!(got[0].as_ref().unwrap(), &vec![0, 1, 2]);
        assert_eq!(got[1].as_ref().unwrap_err().to_string(), "frame 4 is bad");
    }
}
