#![cfg(feature = "render")]
//! One F: the planner's `Evaluator` (the terms each candidate was chosen by), the field's CPU
//! mirror (`render::field::evaluate`) and the GPU field (`shaders/field.wgsl`, its `cs_probe`
//! entry point, which calls the same `evaluate` the fragment shader paints with) agree at the
//! candidates of every displacement of every shipped world, on the CPU adapter (lavapipe).
//! Also: the constants and the uniform layout the Rust side and the WGSL side share, read from
//! the shaders by naga.

use dpna::planner::PlannerKind;
use dpna::render::field::{FieldGrid, FieldLayer, FieldUniform, evaluate};
use dpna::render::renderer::FIELD_WGSL;
use dpna::render::scene::{f_range, field_layer};
use egui_wgpu::wgpu::{self, naga, util::DeviceExt};
use glam::Vec2;

/// F at `points` as the shader computes it: (F without B, B = inf, C = T).
struct Probe {
    pipeline: wgpu::ComputePipeline,
}

impl Probe {
    fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("field probe"),
            source: wgpu::ShaderSource::Wgsl(FIELD_WGSL.into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("field probe"),
            layout: None,
            module: &module,
            entry_point: Some("cs_probe"),
            compilation_options: Default::default(),
            cache: None,
        });
        Self { pipeline }
    }

    fn run(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layer: &FieldLayer,
        points: &[Vec2],
    ) -> Vec<[f32; 4]> {
        let grid = FieldGrid::build(layer);
        let uniform = FieldUniform::from_layer(layer, &grid);
        let storage = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
            // An empty array is bound as one dummy element, as the renderer does.
            let dummy = [0u8; 16];
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: if bytes.is_empty() { &dummy } else { bytes },
                usage: wgpu::BufferUsages::STORAGE | usage,
            })
        };
        let none = wgpu::BufferUsages::empty();
        let uniform_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("uniform"),
            contents: bytemuck::bytes_of(&uniform),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let cells = storage("cells", bytemuck::cast_slice(&grid.cells), none);
        let pts: Vec<[f32; 2]> = grid.points.iter().map(|p| p.to_array()).collect();
        let cell_points = storage("cell points", bytemuck::cast_slice(&pts), none);
        let ranges = storage("ranges", bytemuck::cast_slice(&layer.inputs.ranges), none);
        let free_len = storage(
            "free_len",
            bytemuck::cast_slice(&layer.inputs.free_len),
            none,
        );
        let probe: Vec<[f32; 2]> = points.iter().map(|p| p.to_array()).collect();
        let probe_buf = storage("probe", bytemuck::cast_slice(&probe), none);
        let out_size = (points.len() * 16) as u64;
        let out = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("out"),
            size: out_size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let read = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read"),
            size: out_size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let group = |index: u32, buffers: &[&wgpu::Buffer]| {
            let entries: Vec<_> = buffers
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect();
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &self.pipeline.get_bind_group_layout(index),
                entries: &entries,
            })
        };
        let field_group = group(1, &[&uniform_buf, &cells, &cell_points, &ranges, &free_len]);
        let probe_group = group(2, &[&probe_buf, &out]);
        let empty = group(0, &[]);
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &empty, &[]);
            pass.set_bind_group(1, &field_group, &[]);
            pass.set_bind_group(2, &probe_group, &[]);
            pass.dispatch_workgroups((points.len() as u32).div_ceil(64), 1, 1);
        }
        encoder.copy_buffer_to_buffer(&out, 0, &read, 0, out_size);
        queue.submit([encoder.finish()]);
        let slice = read.slice(..);
        slice.map_async(wgpu::MapMode::Read, |r| r.expect("map"));
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("poll");
        let values: Vec<[f32; 4]> =
            bytemuck::cast_slice(&slice.get_mapped_range().expect("mapped")).to_vec();
        values
    }
}

/// A device on the CPU adapter (lavapipe) with the adapter's own limits: the probe binds six
/// storage buffers, more than the renderer's downlevel limits allow (its fragment shader binds
/// four).
fn cpu_device() -> (wgpu::Device, wgpu::Queue) {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    let adapter = adapters
        .into_iter()
        .find(|a| a.get_info().device_type == wgpu::DeviceType::Cpu)
        .expect("a CPU adapter (lavapipe: apt install mesa-vulkan-drivers)");
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("field probe"),
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .expect("device")
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-4 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn planner_cpu_mirror_and_gpu_field_agree_at_every_candidate_of_every_shipped_world() {
    let (device, queue) = cpu_device();
    let (device, queue) = (&device, &queue);
    let probe = Probe::new(device);
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds");
    let mut worlds: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    worlds.sort();
    assert!(worlds.len() >= 9, "{worlds:?}");
    let (mut checked, mut blocked, mut revisited) = (0usize, 0usize, 0usize);
    for path in &worlds {
        let world = dpna::world::load_world(path).unwrap();
        for kind in [PlannerKind::Dpna, PlannerKind::DpnaGa] {
            let run = dpna::sim::simulate(&world, kind);
            for d in &run.displacements {
                // A routed displacement's F has d_route, which the shader does not know: the
                // scene leaves its field out (the memory layer explains it).
                if d.routed {
                    continue;
                }
                let layer = field_layer(d, &world, f_range(d));
                let points: Vec<Vec2> = d.candidates.iter().map(|c| c.point).collect();
                let gpu = probe.run(device, queue, &layer, &points);
                for (c, g) in d.candidates.iter().zip(&gpu) {
                    let at = format!("{} {kind:?} m = {} at {}", path.display(), d.index, c.point);
                    let t = &c.terms;
                    let cpu = evaluate(&layer.params, &layer.inputs, c.point);
                    // The field draws B's static part (DP, body safety); a predicted moving
                    // obstacle's B is the planner's alone (drawn as the candidate's marker).
                    // (the printed reading's B is the DP test alone)
                    let body = world.planner.reading == dpna::world::Reading::Sum;
                    let planner_blocked = t.outside_dp || (body && t.unsafe_path);
                    assert_eq!(
                        t.b.is_infinite(),
                        planner_blocked || t.moving_conflict(),
                        "B's reasons: {at}"
                    );
                    let planner_finite = t.d_of + t.repulsion + t.revisit;
                    assert_eq!(cpu.blocked, planner_blocked, "B, mirror vs planner: {at}");
                    assert_eq!(cpu.revisited, t.revisited, "C, mirror vs planner: {at}");
                    assert!(
                        close(cpu.f_finite, planner_finite),
                        "F, mirror {} vs planner {planner_finite}: {at}",
                        cpu.f_finite
                    );
                    assert_eq!(g[1] == 1.0, cpu.blocked, "B, GPU vs mirror: {at}");
                    assert_eq!(g[2] == 1.0, cpu.revisited, "C, GPU vs mirror: {at}");
                    assert!(
                        close(g[0], cpu.f_finite),
                        "F, GPU {} vs mirror {}: {at}",
                        g[0],
                        cpu.f_finite
                    );
                    checked += 1;
                    blocked += usize::from(cpu.blocked);
                    revisited += usize::from(cpu.revisited);
                }
            }
        }
    }
    // The comparison saw every kind of point.
    assert!(
        checked > 10_000 && blocked > 100 && revisited > 100,
        "{checked} {blocked} {revisited}"
    );
}

/// A named constant of a WGSL module, by naga.
fn wgsl_constant(module: &naga::Module, name: &str) -> naga::Literal {
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no const {name}"));
    match module.global_expressions[c.init] {
        naga::Expression::Literal(l) => l,
        ref e => panic!("{name} is not a literal: {e:?}"),
    }
}

fn wgsl(source: &str) -> naga::Module {
    naga::front::wgsl::parse_str(source).expect("WGSL parses")
}

fn struct_size(module: &naga::Module, name: &str) -> u32 {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, _) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    layouter[handle].size
}

fn entry_points(module: &naga::Module) -> Vec<String> {
    module.entry_points.iter().map(|e| e.name.clone()).collect()
}

#[test]
fn field_wgsl_shares_its_constants_and_layout_with_the_rust_side() {
    let m = wgsl(FIELD_WGSL);
    assert_eq!(
        wgsl_constant(&m, "D_O_FLOOR"),
        naga::Literal::F32(dpna::planner::eval::D_O_FLOOR)
    );
    assert_eq!(
        wgsl_constant(&m, "DISK_SIDES"),
        naga::Literal::U32(dpna::render::field::DISK_SIDES)
    );
    assert_eq!(
        struct_size(&m, "FieldUniform") as usize,
        std::mem::size_of::<FieldUniform>()
    );
    let entries = entry_points(&m);
    for e in ["vs_main", "fs_main", "cs_probe"] {
        assert!(entries.iter().any(|x| x == e), "{e} in {entries:?}");
    }
}

#[test]
fn shapes_wgsl_kinds_and_entry_points_are_the_tessellators() {
    use dpna::render::tess::{ShapeClass, kind};
    let m = wgsl(dpna::render::renderer::SHAPES_WGSL);
    for (name, value) in [
        ("KIND_FILL", kind::FILL),
        ("KIND_SEGMENT", kind::SEGMENT),
        ("KIND_DISC", kind::DISC),
        ("KIND_RING", kind::RING),
        ("KIND_M_CIRCLE", kind::M_CIRCLE),
        ("KIND_M_CROSS", kind::M_CROSS),
        ("KIND_M_PLUS", kind::M_PLUS),
        ("KIND_M_ASTERISK", kind::M_ASTERISK),
        ("KIND_M_STAR", kind::M_STAR),
        ("KIND_M_SQUARE", kind::M_SQUARE),
    ] {
        assert_eq!(wgsl_constant(&m, name), naga::Literal::U32(value), "{name}");
    }
    // Every KIND_ constant of the shader is one of those.
    let kinds = m
        .constants
        .iter()
        .filter(|(_, c)| c.name.as_deref().is_some_and(|n| n.starts_with("KIND_")))
        .count();
    assert_eq!(kinds, 10);
    let entries = entry_points(&m);
    for class in ShapeClass::ALL {
        assert!(
            entries.iter().any(|e| e == class.entry_point()),
            "{} in {entries:?}",
            class.entry_point()
        );
    }
    assert_eq!(
        struct_size(&m, "Globals") as usize,
        dpna::render::renderer::GLOBALS_SIZE
    );
}
