//! Renders off the input thread, so a render that has to tessellate first (seconds, on first
//! use of a level) never keeps the user from quitting, nor a signal from being honoured.
//!
//! The render runs on a thread of its own with a share of the scene; the caller waits for it,
//! asking `interrupt` every [`POLL`] whether to give up. An abandoned render finishes (or not)
//! on its own; its frame is dropped.

use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

use super::canvas::RenderFn;
use crate::render::{Frame, RenderOptions};
use crate::scene::{Camera, Scene};

/// How often a waiting caller is asked whether to give up.
pub const POLL: Duration = Duration::from_millis(20);

/// The frame, or `None` when `interrupt` said to give up first.
///
/// # Guarantees
/// On `Some`, the render thread has dropped its share of `scene` (it does so before sending),
/// so `Arc::get_mut` on the caller's `scene` succeeds again.
pub fn render(
    render: RenderFn,
    scene: &Arc<Scene>,
    camera: Camera,
    options: RenderOptions,
    interrupt: &mut dyn FnMut() -> bool,
) -> Option<Frame> {
    let (tx, rx) = mpsc::channel();
    let (share, c, o) = (Arc::clone(scene), camera.clone(), options.clone());
    let spawned = std::thread::Builder::new()
        .name("prismview-render".into())
        .spawn(move || {
            let frame = render(&share, &c, &o);
            drop(share);
            let _ = tx.send(frame);
        });
    if spawned.is_err() {
        // No thread to spare: render here, uninterruptibly.
        return Some(render(scene, &camera, &options));
    }
    loop {
        match rx.recv_timeout(POLL) {
            Ok(frame) => return Some(frame),
            Err(mpsc::RecvTimeoutError::Timeout) if interrupt() => return None,
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            // The render panicked: the panic hook has reported it.
            Err(mpsc::RecvTimeoutError::Disconnected) => return None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::RenderStats;

    fn slow(_: &Scene, camera: &Camera, _: &RenderOptions) -> Frame {
        std::thread::sleep(Duration::from_millis(200));
        let n = (camera.width * camera.height) as usize;
        Frame {
            width: camera.width,
            height: camera.height,
            rgba: vec![9; 4 * n].into(),
            solids: 0,
            thickness: vec![0.0; n].into(),
            color_top: None,
            stats: RenderStats::default(),
        }
    }

    #[test]
    fn frames_come_back_and_the_scene_is_ours_again() {
        let mut scene = Arc::new(Scene::default());
        let camera = crate::scene::OrbitView::default().camera(4, 3);
        let f = render(slow, &scene, camera, RenderOptions::default(), &mut || {
            false
        })
        .unwrap();
        assert_eq!((f.width, f.height, f.rgba[0]), (4, 3, 9));
        assert!(Arc::get_mut(&mut scene).is_some());
    }

    #[test]
    fn an_interrupt_gives_up_without_waiting() {
        let scene = Arc::new(Scene::default());
        let camera = crate::scene::OrbitView::default().camera(4, 3);
        let t = std::time::Instant::now();
        let mut asked = 0;
        let f = render(slow, &scene, camera, RenderOptions::default(), &mut || {
            asked += 1;
            asked == 2
        });
        assert!(f.is_none());
        assert!(
            t.elapsed() < Duration::from_millis(150),
            "{:?}",
            t.elapsed()
        );
    }
}
