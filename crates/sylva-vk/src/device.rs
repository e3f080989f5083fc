//! Loading Vulkan, listing and choosing devices, and the logical device with its allocator.

use crate::error::{vkr, Error, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use gpu_allocator::{AllocationSizes, AllocatorDebugSettings};
use std::ffi::CStr;
use std::sync::{Arc, Mutex};

/// Which Vulkan device to use.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum DeviceSelector {
    /// A hardware GPU (discrete first, then integrated) with the ray-tracing extensions; never a
    /// CPU device such as lavapipe. With none, construction fails and the caller falls back to
    /// the CPU renderer.
    #[default]
    Auto,
    /// The first device whose name or driver name contains this text, case-insensitively;
    /// `lavapipe` also matches Mesa's `llvmpipe` CPU device.
    Name(String),
    /// The device at this index of [`list_devices`].
    Index(usize),
}

impl DeviceSelector {
    /// Parses `auto`, a decimal index, or a name substring (the `--device` option).
    pub fn parse(s: &str) -> DeviceSelector {
        let t = s.trim();
        if t.eq_ignore_ascii_case("auto") || t.is_empty() {
            DeviceSelector::Auto
        } else if let Ok(i) = t.parse::<usize>() {
            DeviceSelector::Index(i)
        } else {
            DeviceSelector::Name(t.to_string())
        }
    }

    fn matches(&self, info: &DeviceInfo) -> bool {
        match self {
            DeviceSelector::Auto => false,
            DeviceSelector::Index(i) => info.index == *i,
            DeviceSelector::Name(n) => {
                let n = n.to_lowercase();
                let name = info.name.to_lowercase();
                let driver = info.driver.to_lowercase();
                let lavapipe = (n == "lavapipe" || n == "llvmpipe")
                    && (name.contains("llvmpipe") || driver.contains("llvmpipe"));
                name.contains(&n) || driver.contains(&n) || lavapipe
            }
        }
    }
}

impl std::str::FromStr for DeviceSelector {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Ok(DeviceSelector::parse(s))
    }
}

/// The kind of a Vulkan physical device.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeviceType {
    /// A discrete GPU.
    Discrete,
    /// A GPU integrated with the CPU.
    Integrated,
    /// A virtualised GPU.
    Virtual,
    /// A CPU implementation (lavapipe).
    Cpu,
    /// Anything else.
    Other,
}

impl DeviceType {
    fn from_vk(t: vk::PhysicalDeviceType) -> DeviceType {
        match t {
            vk::PhysicalDeviceType::DISCRETE_GPU => DeviceType::Discrete,
            vk::PhysicalDeviceType::INTEGRATED_GPU => DeviceType::Integrated,
            vk::PhysicalDeviceType::VIRTUAL_GPU => DeviceType::Virtual,
            vk::PhysicalDeviceType::CPU => DeviceType::Cpu,
            _ => DeviceType::Other,
        }
    }
}

impl std::fmt::Display for DeviceType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            DeviceType::Discrete => "discrete",
            DeviceType::Integrated => "integrated",
            DeviceType::Virtual => "virtual",
            DeviceType::Cpu => "cpu",
            DeviceType::Other => "other",
        })
    }
}

/// A Vulkan device as `sylva devices` lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceInfo {
    /// Index in the loader's enumeration order (what `--device INDEX` selects).
    pub index: usize,
    /// The device name (`NVIDIA H100 80GB HBM3`, `llvmpipe (LLVM 15.0.6, 256 bits)`).
    pub name: String,
    /// Discrete, integrated, CPU, ...
    pub device_type: DeviceType,
    /// Driver name and version information (`NVIDIA 550.54.15`, `llvmpipe Mesa 25.0.7`).
    pub driver: String,
    /// Vulkan API version the device supports (`1.3.289`).
    pub api_version: String,
    /// What the renderer needs and the device lacks: extensions, features or the API version;
    /// empty when the device can be used.
    pub missing: Vec<String>,
}

impl DeviceInfo {
    /// Whether the device has everything the renderer needs.
    pub fn is_usable(&self) -> bool {
        self.missing.is_empty()
    }

    /// Name and driver, as [`sylva_render::Renderer::device`] reports it.
    pub fn description(&self) -> String {
        format!("{} ({})", self.name, self.driver)
    }
}

/// Device extensions the renderer enables.
pub(crate) const REQUIRED_EXTENSIONS: [&CStr; 3] = [
    ash::khr::acceleration_structure::NAME,
    ash::khr::ray_tracing_pipeline::NAME,
    ash::khr::deferred_host_operations::NAME,
];

/// Whether the test-only fault `kind` is injected through `SYLVA_VK_FAULT` (issue 7): one of
/// `no_loader`, `no_device`, `oom`, `device_lost`.
pub(crate) fn fault(kind: &str) -> bool {
    std::env::var("SYLVA_VK_FAULT").is_ok_and(|v| v.split(',').any(|f| f.trim() == kind))
}

/// Loads the Vulkan loader at run time.
fn load_entry() -> Result<ash::Entry> {
    if fault("no_loader") {
        return Err(Error::NoLoader(
            "libvulkan.so.1 not loaded (injected by SYLVA_VK_FAULT=no_loader)".into(),
        ));
    }
    // SAFETY: loading libvulkan runs its initialisers; the loader is a well-behaved library and
    // the returned Entry keeps it loaded for as long as any Vulkan object derived from it lives.
    unsafe { ash::Entry::load() }.map_err(|e| {
        Error::NoLoader(format!(
            "{e} (install the Vulkan loader, Debian package libvulkan1)"
        ))
    })
}

fn create_instance(entry: &ash::Entry) -> Result<ash::Instance> {
    // SAFETY: a plain global query on a loaded entry.
    let version = unsafe { entry.try_enumerate_instance_version() }
        .map_err(vkr("vkEnumerateInstanceVersion"))?
        .unwrap_or(vk::API_VERSION_1_0);
    if version < vk::API_VERSION_1_2 {
        return Err(Error::NoLoader(format!(
            "the Vulkan loader supports only API {}.{}; Vulkan 1.2 is needed",
            vk::api_version_major(version),
            vk::api_version_minor(version)
        )));
    }
    let app = vk::ApplicationInfo::default()
        .application_name(c"sylva")
        .engine_name(c"sylva-vk")
        .api_version(vk::API_VERSION_1_2);
    let validation = c"VK_LAYER_KHRONOS_validation";
    let mut layers = Vec::new();
    if std::env::var("SYLVA_VK_VALIDATION").is_ok_and(|v| v == "1") {
        layers.push(validation.as_ptr());
    }
    let info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_layer_names(&layers);
    // SAFETY: `info` and everything it points to outlive the call.
    unsafe { entry.create_instance(&info, None) }.map_err(|r| match r {
        vk::Result::ERROR_INCOMPATIBLE_DRIVER => {
            Error::NoLoader("no Vulkan driver is installed (VK_ERROR_INCOMPATIBLE_DRIVER)".into())
        }
        vk::Result::ERROR_LAYER_NOT_PRESENT => Error::NoLoader(
            "SYLVA_VK_VALIDATION=1 but VK_LAYER_KHRONOS_validation is not installed".into(),
        ),
        other => Error::vk("vkCreateInstance", other),
    })
}

fn cstr_lossy(r: std::result::Result<&CStr, std::ffi::FromBytesUntilNulError>) -> String {
    r.map(|c| c.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Describes physical device `pd` and lists what it lacks.
fn describe(instance: &ash::Instance, index: usize, pd: vk::PhysicalDevice) -> Result<DeviceInfo> {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    // SAFETY: `pd` comes from this instance; the chain holds structs of core Vulkan 1.2.
    unsafe { instance.get_physical_device_properties2(pd, &mut props2) };
    let props = props2.properties;
    let name = cstr_lossy(props.device_name_as_c_str());
    let driver_text = format!(
        "{} {}",
        cstr_lossy(driver.driver_name_as_c_str()),
        cstr_lossy(driver.driver_info_as_c_str())
    )
    .trim()
    .to_string();
    let v = props.api_version;
    let mut missing = Vec::new();
    if v < vk::API_VERSION_1_2 {
        missing.push("Vulkan 1.2".to_string());
    }
    // SAFETY: `pd` comes from this instance.
    let exts = unsafe { instance.enumerate_device_extension_properties(pd) }
        .map_err(vkr("vkEnumerateDeviceExtensionProperties"))?;
    let has = |want: &CStr| {
        exts.iter()
            .any(|e| e.extension_name_as_c_str().is_ok_and(|n| n == want))
    };
    for ext in REQUIRED_EXTENSIONS {
        if !has(ext) {
            missing.push(ext.to_string_lossy().into_owned());
        }
    }
    if v >= vk::API_VERSION_1_2 {
        let mut v12 = vk::PhysicalDeviceVulkan12Features::default();
        let mut accel = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default();
        let mut rt = vk::PhysicalDeviceRayTracingPipelineFeaturesKHR::default();
        let has_accel = has(ash::khr::acceleration_structure::NAME);
        let has_rt = has(ash::khr::ray_tracing_pipeline::NAME);
        {
            let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut v12);
            // Feature structs of an extension are chained only when the device has it.
            if has_accel {
                f2 = f2.push_next(&mut accel);
            }
            if has_rt {
                f2 = f2.push_next(&mut rt);
            }
            // SAFETY: `pd` comes from this instance; the chain holds valid feature structs.
            unsafe { instance.get_physical_device_features2(pd, &mut f2) };
        }
        if v12.buffer_device_address == 0 {
            missing.push("bufferDeviceAddress".into());
        }
        if v12.scalar_block_layout == 0 {
            missing.push("scalarBlockLayout".into());
        }
        if has_accel && accel.acceleration_structure == 0 {
            missing.push("accelerationStructure".into());
        }
        if has_rt && rt.ray_tracing_pipeline == 0 {
            missing.push("rayTracingPipeline".into());
        }
    }
    Ok(DeviceInfo {
        index,
        name,
        device_type: DeviceType::from_vk(props.device_type),
        driver: driver_text,
        api_version: format!(
            "{}.{}.{}",
            vk::api_version_major(v),
            vk::api_version_minor(v),
            vk::api_version_patch(v)
        ),
        missing,
    })
}

fn enumerate(instance: &ash::Instance) -> Result<Vec<(vk::PhysicalDevice, DeviceInfo)>> {
    if fault("no_device") {
        return Ok(Vec::new());
    }
    // SAFETY: a plain query on a live instance.
    let pds = unsafe { instance.enumerate_physical_devices() }
        .map_err(vkr("vkEnumeratePhysicalDevices"))?;
    pds.into_iter()
        .enumerate()
        .map(|(i, pd)| Ok((pd, describe(instance, i, pd)?)))
        .collect()
}

/// Lists every Vulkan device with what each lacks for ray tracing (for `sylva devices`).
///
/// # Errors
/// [`Error::NoLoader`] when Vulkan cannot be loaded; a failed Vulkan query.
pub fn list_devices() -> Result<Vec<DeviceInfo>> {
    let entry = load_entry()?;
    let instance = create_instance(&entry)?;
    let r = enumerate(&instance).map(|v| v.into_iter().map(|(_, d)| d).collect());
    // SAFETY: nothing derived from the instance outlives this function.
    unsafe { instance.destroy_instance(None) };
    r
}

/// Picks the device for `selector` among `devices`.
fn choose(
    selector: &DeviceSelector,
    devices: &[(vk::PhysicalDevice, DeviceInfo)],
) -> Result<usize> {
    let listing = || {
        if devices.is_empty() {
            "the Vulkan loader reports no devices".to_string()
        } else {
            let names: Vec<String> = devices
                .iter()
                .map(|(_, d)| format!("{}: {} ({})", d.index, d.name, d.device_type))
                .collect();
            format!("devices: {}", names.join("; "))
        }
    };
    match selector {
        DeviceSelector::Auto => {
            for want in [DeviceType::Discrete, DeviceType::Integrated] {
                if let Some(i) = devices
                    .iter()
                    .position(|(_, d)| d.device_type == want && d.is_usable())
                {
                    return Ok(i);
                }
            }
            Err(Error::NoDevice(format!(
                "no hardware GPU with {} and {} ({}; a CPU device such as lavapipe is used only when named)",
                ash::khr::ray_tracing_pipeline::NAME.to_string_lossy(),
                ash::khr::acceleration_structure::NAME.to_string_lossy(),
                listing()
            )))
        }
        sel => {
            let i = devices
                .iter()
                .position(|(_, d)| sel.matches(d))
                .ok_or_else(|| {
                    Error::NoDevice(format!("no device matches {sel:?} ({})", listing()))
                })?;
            let d = &devices[i].1;
            if !d.is_usable() {
                return Err(Error::Unsupported {
                    device: d.name.clone(),
                    missing: d.missing.clone(),
                });
            }
            Ok(i)
        }
    }
}

/// Device memory in use, as the sum of live allocations.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MemoryCounters {
    /// Bytes of device-local allocations alive now.
    pub device: u64,
    /// The most `device` has been since the last reset.
    pub device_peak: u64,
    /// Bytes of host-visible allocations alive now.
    pub host: u64,
}

/// What buffers need to free themselves: the device, the allocator and the memory counters.
pub(crate) struct Shared {
    pub device: ash::Device,
    pub allocator: Mutex<Option<Allocator>>,
    pub memory: Mutex<MemoryCounters>,
}

/// Ray-tracing limits of the chosen device.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RtLimits {
    pub handle_size: u32,
    pub handle_alignment: u32,
    pub base_alignment: u32,
    pub scratch_alignment: u64,
    pub max_instances: u64,
    pub max_primitives: u64,
    pub max_dispatch: u64,
}

/// The instance, the chosen device, its queue, command pool and allocator.
pub(crate) struct Context {
    pub info: DeviceInfo,
    pub limits: RtLimits,
    /// What identifies the device's pipeline-cache data.
    pub cache_key: crate::pipeline_cache::DeviceKey,
    pub queue: vk::Queue,
    pub pool: vk::CommandPool,
    pub accel: ash::khr::acceleration_structure::Device,
    pub rt: ash::khr::ray_tracing_pipeline::Device,
    pub shared: Arc<Shared>,
    pub device: ash::Device,
    pub instance: ash::Instance,
    _entry: ash::Entry,
}

impl Context {
    /// Loads Vulkan, picks the device for `selector` and creates the logical device.
    pub fn new(selector: &DeviceSelector) -> Result<Context> {
        let entry = load_entry()?;
        let instance = create_instance(&entry)?;
        match Self::with_instance(&entry, &instance, selector) {
            Ok(ctx) => Ok(ctx),
            Err(e) => {
                // SAFETY: with_instance destroyed everything it created before failing; the
                // entry (the loaded library) is still alive here.
                unsafe { instance.destroy_instance(None) };
                drop(entry);
                Err(e)
            }
        }
    }

    fn with_instance(
        entry: &ash::Entry,
        instance: &ash::Instance,
        selector: &DeviceSelector,
    ) -> Result<Context> {
        let devices = enumerate(instance)?;
        let i = choose(selector, &devices)?;
        let (pd, info) = devices[i].clone();

        let mut rt_props = vk::PhysicalDeviceRayTracingPipelinePropertiesKHR::default();
        let mut as_props = vk::PhysicalDeviceAccelerationStructurePropertiesKHR::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default()
            .push_next(&mut rt_props)
            .push_next(&mut as_props);
        // SAFETY: the device has both extensions (checked by `choose`).
        unsafe { instance.get_physical_device_properties2(pd, &mut props2) };
        let limits_v = props2.properties.limits;
        let cache_key = crate::pipeline_cache::DeviceKey {
            vendor_id: props2.properties.vendor_id,
            device_id: props2.properties.device_id,
            driver_version: props2.properties.driver_version,
            uuid: props2.properties.pipeline_cache_uuid,
        };
        let limits = RtLimits {
            handle_size: rt_props.shader_group_handle_size,
            handle_alignment: rt_props.shader_group_handle_alignment,
            base_alignment: rt_props.shader_group_base_alignment,
            scratch_alignment: as_props.min_acceleration_structure_scratch_offset_alignment as u64,
            max_instances: as_props.max_instance_count,
            max_primitives: as_props.max_primitive_count,
            max_dispatch: (rt_props.max_ray_dispatch_invocation_count as u64)
                .min(limits_v.max_compute_work_group_count[0] as u64 * 64),
        };

        // SAFETY: a plain query on a device of this instance.
        let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
        let family = families
            .iter()
            .position(|f| f.queue_flags.contains(vk::QueueFlags::COMPUTE))
            .ok_or_else(|| Error::Unsupported {
                device: info.name.clone(),
                missing: vec!["a compute queue".into()],
            })? as u32;
        let priorities = [1.0f32];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(family)
            .queue_priorities(&priorities)];
        let ext_names: Vec<*const std::ffi::c_char> =
            REQUIRED_EXTENSIONS.iter().map(|e| e.as_ptr()).collect();
        let mut v12 = vk::PhysicalDeviceVulkan12Features::default()
            .buffer_device_address(true)
            .scalar_block_layout(true);
        let mut accel_f = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default()
            .acceleration_structure(true);
        let mut rt_f =
            vk::PhysicalDeviceRayTracingPipelineFeaturesKHR::default().ray_tracing_pipeline(true);
        let mut f2 = vk::PhysicalDeviceFeatures2::default()
            .push_next(&mut v12)
            .push_next(&mut accel_f)
            .push_next(&mut rt_f);
        let create = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(&ext_names)
            .push_next(&mut f2);
        // SAFETY: the extensions and features requested were checked by `describe`.
        let device =
            unsafe { instance.create_device(pd, &create, None) }.map_err(vkr("vkCreateDevice"))?;
        // SAFETY: queue 0 of `family` was requested above.
        let queue = unsafe { device.get_device_queue(family, 0) };
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: a valid create info for this device.
        let pool = match unsafe { device.create_command_pool(&pool_info, None) } {
            Ok(p) => p,
            Err(r) => {
                // SAFETY: nothing was created from the device yet.
                unsafe { device.destroy_device(None) };
                return Err(Error::vk("vkCreateCommandPool", r));
            }
        };
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: pd,
            debug_settings: AllocatorDebugSettings::default(),
            buffer_device_address: true,
            // 64 MiB blocks keep the reserved memory close to the sum of the allocations.
            allocation_sizes: AllocationSizes::new(64 << 20, 16 << 20),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: only the pool was created from the device.
                unsafe {
                    device.destroy_command_pool(pool, None);
                    device.destroy_device(None);
                }
                return Err(Error::Allocation {
                    what: "the allocator".into(),
                    message: e.to_string(),
                });
            }
        };
        let accel = ash::khr::acceleration_structure::Device::new(instance, &device);
        let rt = ash::khr::ray_tracing_pipeline::Device::new(instance, &device);
        Ok(Context {
            info,
            limits,
            cache_key,
            queue,
            pool,
            accel,
            rt,
            shared: Arc::new(Shared {
                device: device.clone(),
                allocator: Mutex::new(Some(allocator)),
                memory: Mutex::new(MemoryCounters::default()),
            }),
            device,
            instance: instance.clone(),
            _entry: entry.clone(),
        })
    }

    /// Records commands with `record` into a one-time command buffer, submits it and waits.
    ///
    /// # Errors
    /// A failed submission or wait; [`Error::DeviceLost`] names `what`.
    pub fn submit_and_wait(
        &self,
        what: &'static str,
        record: impl FnOnce(vk::CommandBuffer),
    ) -> Result<()> {
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool belongs to this device and is used from one thread at a time
        // (Context is not Sync).
        let cmd = unsafe { self.device.allocate_command_buffers(&alloc) }
            .map_err(vkr("vkAllocateCommandBuffers"))?[0];
        let result = (|| {
            let begin = vk::CommandBufferBeginInfo::default()
                .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            // SAFETY: a freshly allocated command buffer in the initial state.
            unsafe { self.device.begin_command_buffer(cmd, &begin) }
                .map_err(vkr("vkBeginCommandBuffer"))?;
            record(cmd);
            // SAFETY: the buffer is in the recording state.
            unsafe { self.device.end_command_buffer(cmd) }.map_err(vkr("vkEndCommandBuffer"))?;
            // SAFETY: a default fence create info.
            let fence = unsafe {
                self.device
                    .create_fence(&vk::FenceCreateInfo::default(), None)
            }
            .map_err(vkr("vkCreateFence"))?;
            let cmds = [cmd];
            let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
            // SAFETY: the command buffer is executable; the fence is unsignalled.
            let r = unsafe { self.device.queue_submit(self.queue, &submit, fence) }
                .map_err(|r| Error::vk(what, r))
                .and_then(|_| {
                    // SAFETY: waiting on a fence of this device.
                    unsafe { self.device.wait_for_fences(&[fence], true, u64::MAX) }
                        .map_err(|r| Error::vk(what, r))
                });
            // SAFETY: the fence is signalled or the submission failed; either way it is idle.
            unsafe { self.device.destroy_fence(fence, None) };
            r
        })();
        // SAFETY: the command buffer finished executing (or never started).
        unsafe { self.device.free_command_buffers(self.pool, &[cmd]) };
        result
    }

    /// Resets the peak of the device-memory counter to what is alive now.
    pub fn reset_memory_peak(&self) {
        let mut m = self
            .shared
            .memory
            .lock()
            .expect("memory counter lock poisoned");
        m.device_peak = m.device;
    }

    /// The memory counters now.
    pub fn memory(&self) -> MemoryCounters {
        *self
            .shared
            .memory
            .lock()
            .expect("memory counter lock poisoned")
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        // SAFETY: every object created from the device is destroyed before it: the renderer
        // drops its pipeline and buffers first (field order), then the allocator goes here
        // (VULKAN_NOTES.md: drop gpu-allocator before destroying the device).
        unsafe {
            let _ = self.device.device_wait_idle();
            drop(
                self.shared
                    .allocator
                    .lock()
                    .map(|mut a| a.take())
                    .unwrap_or(None),
            );
            self.device.destroy_command_pool(self.pool, None);
            self.device.destroy_device(None);
            self.instance.destroy_instance(None);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(index: usize, name: &str, t: DeviceType, missing: &[&str]) -> DeviceInfo {
        DeviceInfo {
            index,
            name: name.into(),
            device_type: t,
            driver: "drv".into(),
            api_version: "1.3.0".into(),
            missing: missing.iter().map(|s| s.to_string()).collect(),
        }
    }

    #[test]
    fn selector_parses_auto_index_and_name() {
        assert_eq!(DeviceSelector::parse("auto"), DeviceSelector::Auto);
        assert_eq!(DeviceSelector::parse("1"), DeviceSelector::Index(1));
        assert_eq!(
            DeviceSelector::parse("lavapipe"),
            DeviceSelector::Name("lavapipe".into())
        );
    }

    #[test]
    fn auto_prefers_discrete_and_never_picks_a_cpu_device() {
        let pd = vk::PhysicalDevice::null();
        let devs = vec![
            (pd, info(0, "llvmpipe (LLVM 15)", DeviceType::Cpu, &[])),
            (pd, info(1, "Intel", DeviceType::Integrated, &[])),
            (pd, info(2, "NVIDIA H100", DeviceType::Discrete, &[])),
        ];
        assert_eq!(choose(&DeviceSelector::Auto, &devs).unwrap(), 2);
        assert!(matches!(
            choose(&DeviceSelector::Auto, &devs[..1]),
            Err(Error::NoDevice(_))
        ));
        let named = DeviceSelector::Name("lavapipe".into());
        assert_eq!(choose(&named, &devs).unwrap(), 0);
    }

    #[test]
    fn a_named_device_without_extensions_names_them() {
        let pd = vk::PhysicalDevice::null();
        let devs = vec![(
            pd,
            info(
                0,
                "Old GPU",
                DeviceType::Discrete,
                &["VK_KHR_ray_tracing_pipeline"],
            ),
        )];
        let e = choose(&DeviceSelector::Index(0), &devs).unwrap_err();
        assert!(e.to_string().contains("VK_KHR_ray_tracing_pipeline"), "{e}");
        assert!(matches!(
            choose(&DeviceSelector::Auto, &devs),
            Err(Error::NoDevice(_))
        ));
    }
}
