//! Cancelling and following a bake: the progress hook reports a rising fraction that reaches 1
//! for a bake left alone; a bake whose cancel flag is set mid-way returns `Cancelled` at once
//! (no later progress, no layers), both through the library and through the studio's
//! background job, which then has no result to write.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use glam::Vec3;
use velum::bake::irradiance::SkyLight;
use velum::bake::{
    AtlasOptions, BakeControl, BakeError, BakeOptions, BakeScene, bake, bake_with, rebake_sun_with,
};
use velum::panorama::Panorama;
use velum::scene::generate::{TierOptions, stepped_tiers};
use velum::sky::SunLight;
use velum::studio::jobs::{Job, bake_layers};

fn scene() -> (velum::scene::Mesh, BakeScene) {
    let mesh = stepped_tiers(&TierOptions {
        tiers: 4,
        segments: 24,
        ..Default::default()
    })
    .unwrap();
    let scene = BakeScene::new(
        &mesh,
        AtlasOptions {
            texels_per_m: 2.0,
            ..AtlasOptions::default()
        },
    )
    .unwrap();
    (mesh, scene)
}

fn light() -> SkyLight {
    SkyLight {
        panorama: Panorama::from_fn(32, |d| [2000.0 + 1000.0 * d.y.max(0.0); 3]).unwrap(),
        sun: SunLight::new(Vec3::new(-0.5, 0.6, 0.3).normalize(), 1.0, [1.6e9; 3]),
    }
}

fn options() -> BakeOptions {
    BakeOptions {
        sun_samples: 16,
        sky_samples: 32,
        bounce_samples: 32,
        bounces: 1,
        ..BakeOptions::default()
    }
}

#[test]
fn progress_rises_to_one_and_the_hooked_bake_equals_the_plain_one() {
    let (_, scene) = scene();
    let light = light();
    let seen = Mutex::new(Vec::new());
    let report = |f: f32| seen.lock().unwrap().push(f);
    let control = BakeControl {
        cancel: None,
        progress: Some(&report),
    };
    let hooked = bake_with(&scene, &light, &options(), control).unwrap();
    let plain = bake(&scene, &light, &options()).unwrap();
    assert_eq!(hooked.total(), plain.total());
    let mut seen = seen.into_inner().unwrap();
    assert!(seen.len() >= 10, "{} reports", seen.len());
    assert!(seen.iter().all(|f| (0.0..=1.0).contains(f)));
    assert_eq!(*seen.last().unwrap(), 1.0);
    // Reports come from two worker threads, so neighbours may swap; sorted they must span 0–1.
    seen.sort_by(f32::total_cmp);
    assert!(seen[0] < 0.1, "{}", seen[0]);
}

#[test]
fn a_bake_cancelled_mid_way_stops_at_once_with_the_error() {
    let (_, scene) = scene();
    let light = light();
    let cancel = AtomicBool::new(false);
    let seen = Mutex::new(Vec::new());
    // Cancel at the first report past 10 %: the sun layer is done, the sky layer under way.
    let report = |f: f32| {
        seen.lock().unwrap().push(f);
        if f > 0.1 {
            cancel.store(true, Ordering::Relaxed);
        }
    };
    let control = BakeControl {
        cancel: Some(&cancel),
        progress: Some(&report),
    };
    let got = bake_with(&scene, &light, &options(), control);
    assert!(matches!(got, Err(BakeError::Cancelled)), "{:?}", got.err());
    let seen = seen.into_inner().unwrap();
    let last = seen.iter().copied().fold(0.0f32, f32::max);
    // No layer after the cancel was started or finished: progress stopped short of the end.
    assert!(last < 0.5, "progress reached {last} after the cancel");
    assert_eq!(
        BakeError::Cancelled.to_string(),
        "bake cancelled",
        "a clear message"
    );

    // A sun re-bake cancelled before it starts leaves the old layers untouched.
    let mut maps = bake(&scene, &light, &options()).unwrap();
    let before = maps.sun.clone();
    let flag = AtomicBool::new(true);
    let other = SkyLight {
        panorama: light.panorama.clone(),
        sun: SunLight::new(Vec3::new(0.5, 0.5, -0.2).normalize(), 1.0, [1.6e9; 3]),
    };
    let control = BakeControl {
        cancel: Some(&flag),
        progress: None,
    };
    let got = rebake_sun_with(&scene, &other, &options(), &mut maps, control);
    assert!(matches!(got, Err(BakeError::Cancelled)));
    assert_eq!(maps.sun, before);
}

#[test]
fn the_studio_bake_job_cancels_with_no_result() {
    let (mesh, _) = scene();
    let light = light();
    // A bake big enough that it is still running when the cancel arrives.
    let heavy = BakeOptions {
        sky_samples: 4096,
        bounce_samples: 4096,
        ..options()
    };
    let job = Job::spawn("bake", move |p| {
        bake_layers(&mesh, &light, 2.0, &heavy, None, p).map(|b| b.maps.width)
    });
    let start = std::time::Instant::now();
    while job.fraction() < 0.21 && start.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    job.cancel();
    assert_eq!(job.wait().err().as_deref(), Some("cancelled"));
}
