//! Device selection errors and the test-only fault injection (SYLVA_VK_FAULT). One test
//! function, because the faults are process-wide environment variables.

mod common;

use common::*;
use sylva_render::{NoProgress, Renderer};
use sylva_scene::Boundary;
use sylva_vk::{list_devices, DeviceSelector, Error, VulkanRenderer};

fn with_fault<T>(fault: &str, f: impl FnOnce() -> T) -> T {
    std::env::set_var("SYLVA_VK_FAULT", fault);
    let r = f();
    std::env::remove_var("SYLVA_VK_FAULT");
    r
}

#[test]
fn errors_name_what_is_missing() {
    // Injected absence of the loader and of devices, on any machine.
    let e = with_fault("no_loader", || {
        VulkanRenderer::new(DeviceSelector::Auto).err()
    });
    assert!(matches!(e, Some(Error::NoLoader(_))), "{e:?}");
    let e = with_fault("no_loader", || list_devices().err());
    assert!(matches!(e, Some(Error::NoLoader(_))), "{e:?}");
    let loader = list_devices().is_ok();
    if loader {
        let e = with_fault("no_device", || {
            VulkanRenderer::new(DeviceSelector::Name("lavapipe".into())).err()
        });
        assert!(
            matches!(&e, Some(Error::NoDevice(m)) if m.contains("no devices")),
            "{e:?}"
        );
        assert_eq!(
            with_fault("no_device", list_devices)
                .expect("listing")
                .len(),
            0
        );
        // A selector that matches nothing lists the devices there are.
        let e = VulkanRenderer::new(DeviceSelector::Name("no-such-gpu".into())).err();
        assert!(
            matches!(&e, Some(Error::NoDevice(m)) if m.contains("no-such-gpu")),
            "{e:?}"
        );
        let e = VulkanRenderer::new(DeviceSelector::Index(999)).err();
        assert!(matches!(e, Some(Error::NoDevice(_))), "{e:?}");
        // Every device either can ray trace or says what it lacks; a CPU device is never auto.
        for d in list_devices().expect("listing") {
            eprintln!(
                "device {}: {} [{}] lacks {:?}",
                d.index,
                d.description(),
                d.device_type,
                d.missing
            );
            if !d.is_usable() {
                let e = VulkanRenderer::new(DeviceSelector::Index(d.index)).err();
                assert!(
                    matches!(&e, Some(Error::Unsupported { missing, .. }) if *missing == d.missing),
                    "{e:?}"
                );
            }
        }
    }

    // Faults during a render need a working device.
    let Some(mut r) = renderer() else { return };
    assert_eq!(r.backend(), "vulkan");
    assert!(r.device().contains(&r.device_info().name));
    let scene = ground_scene(
        Boundary::Periodic,
        material("soil", &[("red", 0.2, 0.0)], None),
    );
    let spec = spec(
        vec![reflective("red", 0.8)],
        (30.0, 0.0),
        ortho_sensor(5.0, 0.0, 0.0, 1),
        1,
    );
    for (fault, text) in [
        ("oom", "out of device memory"),
        ("device_lost", "device lost"),
    ] {
        let e = with_fault(fault, || {
            r.resolve_and_render(&scene, &spec, &NoProgress).err()
        });
        match e {
            Some(sylva_render::Error::Backend { backend, message }) => {
                assert_eq!(backend, "vulkan");
                assert!(message.contains(text), "{fault}: {message}");
            }
            other => panic!("{fault}: expected a backend error, got {other:?}"),
        }
    }
    // After the injected failures the renderer still works.
    let out = r
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("render after faults");
    let (m, _) = out.views[0].bands[0].image_mean();
    assert!((std::f64::consts::PI * m - 0.2).abs() < 1e-5, "{m}");
    // A spec error stays a spec error, not a backend error.
    let mut bad = spec.clone();
    bad.bands[0].name = "nir".into();
    let e = r.resolve_and_render(&scene, &bad, &NoProgress).err();
    assert!(matches!(e, Some(sylva_render::Error::Spec(_))), "{e:?}");
}
