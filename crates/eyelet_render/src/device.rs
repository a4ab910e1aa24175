//! Device set-up: the wgpu instance, adapter, device and queue the renderer draws with, and
//! what the adapter can do ([`Capabilities`]).
//!
//! [`GpuContext::headless`] creates its own, on the backend `WGPU_BACKEND` names (`vulkan`,
//! `gl`) or the best available. [`GpuContext::from_parts`] wraps a device created elsewhere
//! (OpenXR creates the Vulkan device through `XR_KHR_vulkan_enable2`);
//! [`GpuContext::from_instance`] creates one on an instance made elsewhere (a desktop
//! window's, which knows the display its surface presents to).

use std::sync::{Arc, Mutex};

use crate::RenderError;

/// What the adapter (and the device the renderer was given) can do, read once at set-up.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Capabilities {
    /// The backend in use (`"vulkan"`, `"gl"`, ...).
    pub backend: wgpu::Backend,
    /// The adapter's name, as the driver reports it (`"llvmpipe (LLVM 15.0.6, 256 bits)"`).
    pub adapter_name: String,
    /// Both eyes in one pass: `Features::MULTIVIEW` enabled with `max_multiview_view_count`
    /// of at least 2, and a probe frame drawn correctly into both layers.
    pub multiview: bool,
    /// The device has `Features::MULTIVIEW` (whether or not the probe passed).
    pub multiview_feature: bool,
    /// Why multiview is not used although the device has the feature (the driver failed the
    /// probe: Mesa 22's lavapipe draws view 1's clipped triangles into the wrong layer).
    pub multiview_broken: Option<String>,
    /// Multisampled 2-layer textures (`Features::MULTISAMPLE_ARRAY`), so MSAA works with
    /// multiview.
    pub multisample_array: bool,
    /// Why 4× MSAA in one pass per eye is resolved by a draw into each target layer instead
    /// of the pass's resolve attachment: the driver failed the resolve probe (Mesa 22's
    /// lavapipe resolves layer 0 into layer 0 whatever the views say). `None` where the
    /// resolve attachment addresses the layer.
    pub layer_resolve_broken: Option<String>,
    /// Why the mesh pipelines write each fragment's depth from the fragment stage
    /// (`@builtin(frag_depth)`, the reversed-Z `near / d` from the interpolated `1 / w`)
    /// instead of leaving it to the rasterizer: the driver failed the depth probe, where the
    /// nearer of two squares a hair apart at 400–794 m lost the depth test. wgpu's GL backend
    /// fails it: it rewrites clip z as `2z − w`, so `ndc = 2·near/d − 1` lies near −1 in f32
    /// steps of ~6e-8, which GL's window transform `(ndc + 1) / 2` carries into the depth:
    /// two surfaces 1 mm apart at 100 m are then told apart by chance. `None` where the
    /// rasterized depth keeps the float's precision (the early depth test stays on).
    /// Tests and benchmarks set or clear it on a cloned context to force either path.
    pub depth_precision_lost: Option<String>,
    /// GPU timestamps around the passes (`Features::TIMESTAMP_QUERY`).
    pub timestamps: bool,
    /// Whether `Rgba16Float` can be rendered to and blended (NaN/Inf scans).
    pub float16_target: bool,
    /// User clip distances (`Features::CLIP_DISTANCES`): the scene's draws are clipped to
    /// the octagon around each eye's visible area where a hidden area is set
    /// ([`RendererSettings::clip_hidden_area`](crate::RendererSettings::clip_hidden_area)).
    pub clip_distances: bool,
}

/// A validation or out-of-memory error the device raised outside an error scope; the next
/// frame returns it instead of wgpu panicking.
pub(crate) type ErrorSlot = Arc<Mutex<Option<String>>>;

/// The wgpu objects the renderer uses: cheap to clone (each is reference-counted).
#[derive(Clone, Debug)]
pub struct GpuContext {
    /// The instance the adapter came from.
    pub instance: wgpu::Instance,
    /// The adapter (physical device).
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the device can do.
    pub caps: Capabilities,
    pub(crate) errors: ErrorSlot,
}

/// The features the renderer asks for where the adapter has them; none is required.
fn wanted_features(adapter: &wgpu::Adapter) -> wgpu::Features {
    let have = adapter.features();
    let mut want = wgpu::Features::empty();
    if have.contains(wgpu::Features::MULTIVIEW) && adapter.limits().max_multiview_view_count >= 2 {
        want |= wgpu::Features::MULTIVIEW;
    }
    for f in [
        wgpu::Features::MULTISAMPLE_ARRAY,
        wgpu::Features::TIMESTAMP_QUERY,
        wgpu::Features::CLIP_DISTANCES,
    ] {
        if have.contains(f) {
            want |= f;
        }
    }
    want
}

impl GpuContext {
    /// Creates a headless instance, adapter and device on the backends `WGPU_BACKEND` names
    /// (without it: Vulkan, else GL), with multiview, multisampled arrays and timestamp queries
    /// enabled where the adapter has them.
    ///
    /// With no adapter at all this is [`RenderError::NoAdapter`], whose message names what to
    /// install; it never panics.
    pub fn headless() -> Result<Self, RenderError> {
        // An empty WGPU_BACKEND names no backend: treat it as unset.
        if let Some(backends) = wgpu::Backends::from_env().filter(|b| !b.is_empty()) {
            return Self::headless_on(backends);
        }
        // The primary backends first, GL only without them: opening EGL when Vulkan is there
        // costs start-up time and prints display-probing noise.
        Self::headless_on(wgpu::Backends::PRIMARY).or_else(|_| {
            Self::headless_on(wgpu::Backends::SECONDARY).map_err(|_| RenderError::NoAdapter {
                backends: format!("{:?}", wgpu::Backends::all()),
            })
        })
    }

    /// [`headless`](Self::headless) on the given backends.
    pub fn headless_on(backends: wgpu::Backends) -> Result<Self, RenderError> {
        let available = wgpu::Instance::enabled_backend_features();
        if !available.intersects(backends) {
            return Err(RenderError::NoAdapter {
                backends: format!("{backends:?}"),
            });
        }
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        if backends == wgpu::Backends::NOOP {
            // Named alone, so wanted (wgpu offers it only when enabled; among other backends
            // it could win the adapter request over a real one). With the default limits:
            // the noop adapter's own are unbounded, more bind groups than wgpu-core's derived
            // pipeline layouts hold.
            desc.backend_options.noop = wgpu::NoopBackendOptions {
                limits: Some(wgpu::Limits::default()),
                ..wgpu::NoopBackendOptions::enabled()
            };
        }
        Self::from_instance(wgpu::Instance::new(desc), None).map_err(|e| match e {
            RenderError::NoAdapter { .. } => RenderError::NoAdapter {
                backends: format!("{backends:?}"),
            },
            e => e,
        })
    }

    /// An adapter and device from `instance`, set up as [`headless`](Self::headless) does,
    /// where the adapter can present to `compatible_surface` when one is given.
    ///
    /// For a window: create the instance with the window system's display handle
    /// (`wgpu::InstanceDescriptor::new_with_display_handle_from_env`; the GL backend cannot
    /// present through EGL without it), create the surface from that instance, then the
    /// context here, so the renderer's device and the surface share one instance and
    /// adapter. Without an adapter this is [`RenderError::NoAdapter`] naming the instance's
    /// backends.
    pub fn from_instance(
        instance: wgpu::Instance,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, RenderError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface,
            apply_limit_buckets: false,
        }))
        .map_err(|_| RenderError::NoAdapter {
            backends: format!(
                "{:?}",
                wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all())
            ),
        })?;
        let required_features = wanted_features(&adapter);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("eyelet"),
            required_features,
            required_limits: adapter.limits(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| RenderError::RequestDevice(e.to_string()))?;
        Ok(Self::from_parts(instance, adapter, device, queue))
    }

    /// Wraps a device the renderer did not create (OpenXR's Vulkan device lifted into wgpu).
    /// What it can do is read from the device's enabled features and limits.
    #[must_use]
    pub fn from_parts(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
        device: wgpu::Device,
        queue: wgpu::Queue,
    ) -> Self {
        let features = device.features();
        let limits = device.limits();
        let info = adapter.get_info();
        if suggests_malloc_tunable(
            info.device_type,
            std::env::var("GLIBC_TUNABLES").ok().as_deref(),
        ) {
            static SAID: std::sync::Once = std::sync::Once::new();
            SAID.call_once(|| {
                tracing::info!(
                    adapter = %info.name,
                    "a software rasterizer: run with GLIBC_TUNABLES={SOFTWARE_MALLOC_TUNABLE} \
                     for about twice the frame rate at 10,000 cubes (its per-draw buffers are \
                     otherwise handed back to the system and faulted in again every draw)"
                );
            });
        }
        let f16 = format_features(&adapter, &device, wgpu::TextureFormat::Rgba16Float);
        let multiview_feature =
            features.contains(wgpu::Features::MULTIVIEW) && limits.max_multiview_view_count >= 2;
        let mut caps = Capabilities {
            backend: info.backend,
            adapter_name: info.name,
            multiview: multiview_feature,
            multiview_feature,
            multiview_broken: None,
            multisample_array: features.contains(wgpu::Features::MULTISAMPLE_ARRAY),
            layer_resolve_broken: None,
            depth_precision_lost: None,
            timestamps: features.contains(wgpu::Features::TIMESTAMP_QUERY),
            float16_target: f16
                .allowed_usages
                .contains(wgpu::TextureUsages::RENDER_ATTACHMENT),
            clip_distances: features.contains(wgpu::Features::CLIP_DISTANCES),
        };
        let errors: ErrorSlot = Arc::default();
        let slot = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut s) = slot.lock() {
                s.get_or_insert_with(|| e.to_string());
            }
        }));
        let mut ctx = Self {
            instance,
            adapter,
            device,
            queue,
            caps: caps.clone(),
            errors,
        };
        if ctx.draws_nothing() {
            // No probe can pass where nothing is drawn: the frame is set up as on lavapipe
            // (a pass per eye, the rasterized depth), so its CPU work is that frame's.
            caps.multiview = false;
            caps.multiview_broken = Some(NOOP_DRAWS_NOTHING.into());
            ctx.caps = caps;
            return ctx;
        }
        if multiview_feature && let Err(why) = crate::probe::multiview(&ctx) {
            caps.multiview = false;
            caps.multiview_broken = Some(why);
        }
        caps.layer_resolve_broken = crate::probe::layer_resolve(&ctx).err();
        caps.depth_precision_lost = crate::probe::depth_precision(&ctx).err();
        ctx.caps = caps;
        ctx
    }

    /// Whether this is wgpu's noop backend (`WGPU_BACKEND=noop`): wgpu-core records,
    /// validates and tracks every frame as on a GPU, but no pass runs and textures hold no
    /// texels. It measures the CPU's share of a frame with no driver and no software
    /// rasterizer sharing the cores (`eyelet bench scale --backends noop`); images read
    /// back from it are refused ([`RenderError::Readback`]).
    ///
    /// ```
    /// use eyelet_render::GpuContext;
    /// let ctx = GpuContext::headless_on(wgpu::Backends::NOOP)?;
    /// assert!(ctx.draws_nothing());
    /// assert_eq!(ctx.backend_name(), "noop");
    /// # Ok::<(), eyelet_render::RenderError>(())
    /// ```
    #[must_use]
    pub fn draws_nothing(&self) -> bool {
        self.caps.backend == wgpu::Backend::Noop
    }

    /// What `format` can do on this device: the adapter's answer, or on the noop backend
    /// (which reports none) what WebGPU guarantees every adapter, so its frames are checked
    /// as any GPU's would be.
    #[must_use]
    pub fn texture_format_features(
        &self,
        format: wgpu::TextureFormat,
    ) -> wgpu::TextureFormatFeatures {
        format_features(&self.adapter, &self.device, format)
    }

    /// The backend's name in lower case (`"vulkan"`, `"gl"`), as [`FrameStats`](crate::FrameStats)
    /// reports it.
    #[must_use]
    pub fn backend_name(&self) -> &'static str {
        match self.caps.backend {
            wgpu::Backend::Vulkan => "vulkan",
            wgpu::Backend::Gl => "gl",
            wgpu::Backend::Metal => "metal",
            wgpu::Backend::Dx12 => "dx12",
            wgpu::Backend::BrowserWebGpu => "webgpu",
            wgpu::Backend::Noop => "noop",
        }
    }

    /// Takes the first error the device raised outside a frame since the last call.
    pub(crate) fn take_error(&self) -> Option<String> {
        self.errors.lock().ok().and_then(|mut s| s.take())
    }

    /// Blocks until the queue has finished all submitted work.
    pub fn wait_idle(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(drop)
            .map_err(|e| RenderError::Gpu(e.to_string()))
    }
}

/// [`GpuContext::texture_format_features`] before the context exists.
fn format_features(
    adapter: &wgpu::Adapter,
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
) -> wgpu::TextureFormatFeatures {
    if adapter.get_info().backend == wgpu::Backend::Noop {
        format.guaranteed_format_features(device.features())
    } else {
        adapter.get_texture_format_features(format)
    }
}

/// Why nothing can be read back or probed on the noop backend.
pub(crate) const NOOP_DRAWS_NOTHING: &str =
    "the noop backend draws nothing: no pass runs and textures hold no texels";

/// The glibc tunable that keeps a software rasterizer's freed memory in the process: Mesa's
/// lavapipe and llvmpipe allocate each draw's vertex outputs afresh, and glibc's default
/// trim threshold hands them back to the system (`madvise`) when freed, so every draw
/// faults them in again: about half of a 10,000-cube frame (`docs/benchmarks.md`).
pub const SOFTWARE_MALLOC_TUNABLE: &str = "glibc.malloc.trim_threshold=268435456";

/// Whether to suggest [`SOFTWARE_MALLOC_TUNABLE`]: on a CPU adapter, in a glibc process
/// whose `GLIBC_TUNABLES` (`tunables`) sets no trim threshold. It must be set before the
/// process starts, so the renderer can only say so (once, through `tracing`).
///
/// ```
/// use eyelet_render::suggests_malloc_tunable;
/// use wgpu::DeviceType;
/// let glibc = cfg!(all(target_os = "linux", target_env = "gnu"));
/// assert_eq!(suggests_malloc_tunable(DeviceType::Cpu, None), glibc);
/// assert!(!suggests_malloc_tunable(DeviceType::DiscreteGpu, None));
/// let set = "glibc.malloc.trim_threshold=268435456";
/// assert!(!suggests_malloc_tunable(DeviceType::Cpu, Some(set)));
/// ```
#[must_use]
pub fn suggests_malloc_tunable(device_type: wgpu::DeviceType, tunables: Option<&str>) -> bool {
    cfg!(all(target_os = "linux", target_env = "gnu"))
        && device_type == wgpu::DeviceType::Cpu
        && !tunables.is_some_and(|t| t.contains("glibc.malloc.trim_threshold"))
}
