//! The GPU: adapter choice, the device, and the small helpers every pipeline uses.
//!
//! Design: one `Gpu` per process (tests share one through `Gpu::shared`), so parallel
//! test threads never create several software devices that fight over two cores.
//! `--adapter auto` takes a hardware adapter when wgpu sees one, else the software
//! one (lavapipe on Vulkan, llvmpipe on GL); the same WGSL runs on both.

use crate::error::{Error, Result};
use std::sync::{Arc, Mutex, OnceLock};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum AdapterChoice {
    /// A hardware adapter if present, else the software one.
    #[default]
    Auto,
    /// Only a hardware (discrete, integrated or virtual) GPU.
    Hardware,
    /// Only a software (CPU) adapter.
    Software,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum BackendChoice {
    /// Whatever the platform offers (Vulkan, Metal, DX12, GL).
    #[default]
    All,
    Vulkan,
    Gl,
    Metal,
    Dx12,
}

impl BackendChoice {
    fn backends(self) -> wgpu::Backends {
        match self {
            BackendChoice::All => wgpu::Backends::all(),
            BackendChoice::Vulkan => wgpu::Backends::VULKAN,
            BackendChoice::Gl => wgpu::Backends::GL,
            BackendChoice::Metal => wgpu::Backends::METAL,
            BackendChoice::Dx12 => wgpu::Backends::DX12,
        }
    }
}

/// The command-line flags that pick a device.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct GpuArgs {
    /// Which adapter: auto (hardware if present, else software), hardware, software.
    #[arg(long, value_enum, default_value_t = AdapterChoice::Auto)]
    pub adapter: AdapterChoice,
    /// Which wgpu backend.
    #[arg(long, value_enum, default_value_t = BackendChoice::All)]
    pub backend: BackendChoice,
}

pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub features: wgpu::Features,
    /// The first error wgpu reported outside an error scope (`take_error`).
    errors: Arc<Mutex<Option<String>>>,
}

const HOW_TO_GET_ONE: &str = "install a Vulkan driver; on a CPU-only Debian/Ubuntu machine: \
`apt-get install mesa-vulkan-drivers` (the lavapipe software adapter), then run `lindblad adapters`";

fn is_software(info: &wgpu::AdapterInfo) -> bool {
    info.device_type == wgpu::DeviceType::Cpu
        || info.name.to_lowercase().contains("llvmpipe")
        || info.name.to_lowercase().contains("lavapipe")
        || info.name.to_lowercase().contains("swiftshader")
}

/// lavapipe runs compute dispatches on a pool of `LP_NUM_THREADS` threads (Mesa's
/// default: one per core). With one per core the 2-core machine this project is
/// measured on left a core idle much of the time on small grids (user time ≈ wall
/// time): over 8-second runs at 96×160, 5.9–7.1e6 cell updates/s with 2 threads
/// against 7.7–7.9e6 with 4; the test suite's hydro tests took 52 s instead of 32 s;
/// 384×640 is unchanged within the noise. Unless the user chose a value, ask for
/// twice as many threads as cores. Only Mesa's software drivers read the variable; set once, before any
/// instance exists (later reads are Mesa's own).
fn tune_software_threads() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if std::env::var_os("LP_NUM_THREADS").is_none() {
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            std::env::set_var("LP_NUM_THREADS", (2 * cores).max(4).to_string());
        }
    });
}

/// Mesa's implicit Vulkan layer `VK_LAYER_MESA_device_select` puts the GPU that drives
/// the screen first by asking the display server: for every Vulkan instance it calls
/// libwayland's `wl_display_connect`, which prints "error: XDG_RUNTIME_DIR is invalid or
/// not set in the environment." when that variable is missing, as on any headless
/// server or batch node. Nothing fails; the message is noise, and the order the layer
/// finds is not what picks lindblad's adapter (`Gpu::new` ranks them itself). Where
/// the probe can only fail that way (no usable XDG_RUNTIME_DIR) and the user has not
/// configured the layer, switch it off through its own documented variable
/// (`NODEVICE_SELECT=1`, its manifest's `disable_environment`). With a runtime dir, or
/// with any of the layer's variables set, nothing changes.
pub fn should_disable_device_select(var: impl Fn(&str) -> Option<std::ffi::OsString>) -> bool {
    const USER_CHOICES: &[&str] = &[
        "NODEVICE_SELECT",
        "MESA_VK_DEVICE_SELECT",
        "MESA_VK_DEVICE_SELECT_FORCE_DEFAULT_DEVICE",
        "DRI_PRIME",
    ];
    if USER_CHOICES.iter().any(|k| var(k).is_some()) {
        return false;
    }
    match var("XDG_RUNTIME_DIR") {
        None => true,
        Some(d) => d.is_empty() || !std::path::Path::new(&d).is_dir(),
    }
}

fn quiet_headless_device_select() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if should_disable_device_select(|k| std::env::var_os(k)) {
            std::env::set_var("NODEVICE_SELECT", "1");
        }
    });
}

fn instance(backend: BackendChoice) -> wgpu::Instance {
    tune_software_threads();
    quiet_headless_device_select();
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = backend.backends();
    wgpu::Instance::new(desc)
}

/// Every adapter wgpu sees for `backend`.
pub fn list_adapters(backend: BackendChoice) -> Vec<wgpu::Adapter> {
    pollster::block_on(instance(backend).enumerate_adapters(backend.backends()))
}

/// One line per adapter: name, backend, device type, f64 support.
pub fn describe_adapters(backend: BackendChoice) -> Vec<serde_json::Value> {
    list_adapters(backend)
        .iter()
        .map(|a| {
            let info = a.get_info();
            serde_json::json!({
                "name": info.name,
                "backend": format!("{:?}", info.backend),
                "device_type": format!("{:?}", info.device_type),
                "software": is_software(&info),
                "shader_f64": a.features().contains(wgpu::Features::SHADER_F64),
                "timestamps": a.features().contains(wgpu::Features::TIMESTAMP_QUERY),
                "driver": info.driver,
            })
        })
        .collect()
}

/// The adapter's own limits wherever an ensemble's size meets one (buffers, bindings,
/// dispatch sizes, workgroups; `hydro::limits` checks against them), wgpu's defaults
/// elsewhere.
fn requested_limits(a: &wgpu::Limits) -> wgpu::Limits {
    wgpu::Limits {
        max_storage_buffer_binding_size: a.max_storage_buffer_binding_size,
        max_buffer_size: a.max_buffer_size,
        max_storage_buffers_per_shader_stage: a.max_storage_buffers_per_shader_stage,
        max_compute_workgroups_per_dimension: a.max_compute_workgroups_per_dimension,
        max_compute_workgroup_size_x: a.max_compute_workgroup_size_x,
        max_compute_workgroup_size_y: a.max_compute_workgroup_size_y,
        max_compute_workgroup_size_z: a.max_compute_workgroup_size_z,
        max_compute_invocations_per_workgroup: a.max_compute_invocations_per_workgroup,
        max_compute_workgroup_storage_size: a.max_compute_workgroup_storage_size,
        ..Default::default()
    }
}

fn rank(info: &wgpu::AdapterInfo) -> u32 {
    // Prefer Vulkan over GL (compute on GL is slower and lacks f64), and discrete GPUs.
    let backend = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
        _ => 10,
    };
    let kind = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        _ => 3,
    };
    backend + kind
}

impl Gpu {
    pub fn new(args: GpuArgs) -> Result<Gpu> {
        let adapters = list_adapters(args.backend);
        let mut candidates: Vec<wgpu::Adapter> = adapters
            .into_iter()
            .filter(|a| {
                let info = a.get_info();
                match args.adapter {
                    AdapterChoice::Auto => true,
                    AdapterChoice::Hardware => !is_software(&info),
                    AdapterChoice::Software => is_software(&info),
                }
            })
            .collect();
        if candidates.is_empty() {
            return Err(Error::NoAdapter(format!(
                "wgpu found no {:?} adapter on backend {:?}; {HOW_TO_GET_ONE}",
                args.adapter, args.backend
            )));
        }
        // Auto: hardware first, then software; within each, the best backend.
        candidates.sort_by_key(|a| {
            let info = a.get_info();
            (is_software(&info) as u32, rank(&info))
        });
        let adapter = candidates.remove(0);
        let info = adapter.get_info();
        let wanted = wgpu::Features::SHADER_F64 | wgpu::Features::TIMESTAMP_QUERY;
        let features = adapter.features() & wanted;
        let limits = requested_limits(&adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("lindblad"),
            required_features: features,
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| {
            Error::NoAdapter(format!(
                "adapter `{}` refused a device: {e}; {HOW_TO_GET_ONE}",
                info.name
            ))
        })?;
        // Without a handler wgpu panics on an error outside a scope; keep the first
        // one for `take_error`, which turns it into a run error.
        let errors: Arc<Mutex<Option<String>>> = Arc::default();
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let mut first = sink.lock().unwrap_or_else(|p| p.into_inner());
            first.get_or_insert_with(|| e.to_string());
        }));
        Ok(Gpu {
            device,
            queue,
            info,
            features,
            errors,
        })
    }

    /// The first GPU error since the last call, as a run error (exit code 1): a
    /// command or resource the device refused after the limits check passed (out of
    /// memory, a lost device).
    pub fn take_error(&self) -> Result<()> {
        let mut first = self.errors.lock().unwrap_or_else(|p| p.into_inner());
        match first.take() {
            None => Ok(()),
            Some(e) => Err(Error::Run(format!("the GPU reported an error: {e}"))),
        }
    }

    /// One device for the whole process (tests): the first call picks it.
    pub fn shared() -> Result<Arc<Gpu>> {
        static SHARED: OnceLock<std::result::Result<Arc<Gpu>, String>> = OnceLock::new();
        SHARED
            .get_or_init(|| {
                Gpu::new(GpuArgs::default())
                    .map(Arc::new)
                    .map_err(|e| e.to_string())
            })
            .clone()
            .map_err(Error::NoAdapter)
    }

    pub fn has_f64(&self) -> bool {
        self.features.contains(wgpu::Features::SHADER_F64)
    }

    pub fn is_software(&self) -> bool {
        is_software(&self.info)
    }

    pub fn backend_name(&self) -> String {
        format!("{:?}", self.info.backend)
    }

    /// Block until the queue is idle.
    pub fn wait(&self) {
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
    }

    /// Read a buffer range back to the host (blocking; only outside the step loop or
    /// on a buffer whose submission is already behind the one the GPU is working on).
    pub fn read_buffer(&self, buf: &wgpu::Buffer, offset: u64, size: u64) -> Vec<u8> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(buf, offset, &staging, 0, size);
        self.queue.submit([enc.finish()]);
        map_read(self, &staging, size)
    }
}

/// Map a MAP_READ buffer and copy its first `size` bytes out.
pub fn map_read(gpu: &Gpu, staging: &wgpu::Buffer, size: u64) -> Vec<u8> {
    let slice = staging.slice(0..size);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    gpu.wait();
    rx.recv()
        .expect("map callback runs during poll")
        .expect("mapping a readback buffer");
    let out = slice
        .get_mapped_range()
        .expect("a mapped readback range")
        .to_vec();
    staging.unmap();
    out
}

#[cfg(test)]
mod tests {
    use super::should_disable_device_select;
    use std::ffi::OsString;

    fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<OsString> + 'a {
        move |k| {
            pairs
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| OsString::from(v))
        }
    }

    #[test]
    fn device_select_is_switched_off_only_where_its_probe_can_only_fail() {
        assert!(should_disable_device_select(env(&[])));
        assert!(should_disable_device_select(env(&[(
            "XDG_RUNTIME_DIR",
            ""
        )])));
        assert!(should_disable_device_select(env(&[(
            "XDG_RUNTIME_DIR",
            "/nonexistent/lindblad-runtime-dir"
        )])));
        let tmp = std::env::temp_dir();
        let tmp = tmp.to_str().unwrap();
        assert!(!should_disable_device_select(env(&[(
            "XDG_RUNTIME_DIR",
            tmp
        )])));
        for k in [
            "NODEVICE_SELECT",
            "MESA_VK_DEVICE_SELECT",
            "MESA_VK_DEVICE_SELECT_FORCE_DEFAULT_DEVICE",
            "DRI_PRIME",
        ] {
            assert!(!should_disable_device_select(env(&[(k, "1")])), "{k}");
        }
    }
}
