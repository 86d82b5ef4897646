//! Device time round a batch of steps: a timestamp at the start of the
//! batch's first command buffer and one at the end of its last, each in an
//! empty compute pass (timestamp queries at pass boundaries, the one kind
//! every adapter with `TIMESTAMP_QUERY` has). `rbc-sph bench` prints it
//! beside the host's wall time; runs do not start it.

/// The two timestamps and their readback.
pub struct Clock {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    /// Nanoseconds per tick.
    period_ns: f64,
    /// Device seconds over every batch timed.
    pub seconds: f64,
}

/// `count` timestamp queries and the two buffers their ticks go through
/// (resolved into the first, copied into the second to be mapped).
pub fn query_buffers(
    device: &wgpu::Device,
    label: &str,
    count: u32,
) -> (wgpu::QuerySet, wgpu::Buffer, wgpu::Buffer) {
    let buffer = |suffix: &str, usage| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(&format!("{label}.{suffix}")),
            size: 8 * count as u64,
            usage,
            mapped_at_creation: false,
        })
    };
    (
        device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some(label),
            ty: wgpu::QueryType::Timestamp,
            count,
        }),
        buffer(
            "resolve",
            wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
        ),
        buffer(
            "read",
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        ),
    )
}

impl Clock {
    /// A clock on `device` (which must have been opened with timestamp queries).
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Clock {
        let (set, resolve, read) = query_buffers(device, "rbc.clock", 2);
        Clock {
            set,
            resolve,
            read,
            period_ns: queue.get_timestamp_period() as f64,
            seconds: 0.0,
        }
    }

    /// The batch's start, encoded before its first step.
    pub fn start(&self, enc: &mut wgpu::CommandEncoder) {
        self.mark(enc, Some(0), None);
    }

    /// The batch's end, encoded after its last step, with the readback copy.
    pub fn stop(&self, enc: &mut wgpu::CommandEncoder) {
        self.mark(enc, None, Some(1));
        enc.resolve_query_set(&self.set, 0..2, &self.resolve, 0);
        enc.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, Some(16));
    }

    fn mark(&self, enc: &mut wgpu::CommandEncoder, begin: Option<u32>, end: Option<u32>) {
        let _ = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("rbc.clock"),
            timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
                query_set: &self.set,
                beginning_of_pass_write_index: begin,
                end_of_pass_write_index: end,
            }),
        });
    }

    /// Add the batch just finished (the device idle after it) to `seconds`.
    pub fn read(&mut self, device: &wgpu::Device) {
        if let [a, b] = read_back::<u64>(device, &self.read)[..] {
            self.seconds += b.saturating_sub(a) as f64 * self.period_ns * 1e-9;
        }
    }
}

/// What was copied into a mappable buffer (timestamp ticks, a counter),
/// once the device is done.
pub fn read_back<T: bytemuck::Pod>(device: &wgpu::Device, buffer: &wgpu::Buffer) -> Vec<T> {
    buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    let _ = device.poll(wgpu::PollType::wait_indefinitely());
    let words = buffer
        .slice(..)
        .get_mapped_range()
        .map(|m| bytemuck::cast_slice::<u8, T>(&m).to_vec())
        .unwrap_or_default();
    buffer.unmap();
    words
}

/// The time of one dependent, empty dispatch: `count` dispatches in one
/// pass, each adding 1 to the counter the one before wrote. Returns the
/// host's seconds for the submission, the device's where it has timestamp
/// queries, and the counter (which must be `count`: every dispatch ran, in
/// order).
pub fn dispatch_gap(ctx: &super::GpuContext, count: u32) -> (f64, Option<f64>, u32) {
    use wgpu::util::DeviceExt;
    let dev = &ctx.device;
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("dispatch_gap"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/dispatch_gap.wgsl").into()),
    });
    let pipeline = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("dispatch_gap"),
        layout: None,
        module: &module,
        entry_point: Some("tick"),
        compilation_options: Default::default(),
        cache: None,
    });
    let counter = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("rbc.dispatch_gap"),
        contents: &[0u8; 4],
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
    });
    let read = dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("rbc.dispatch_gap.read"),
        size: 4,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("dispatch_gap"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: counter.as_entire_binding(),
        }],
    });
    let mut clock = ctx.timestamps.then(|| Clock::new(dev, &ctx.queue));
    let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("rbc.dispatch_gap"),
    });
    if let Some(c) = &clock {
        c.start(&mut enc);
    }
    {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("dispatch_gap"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        for _ in 0..count {
            pass.dispatch_workgroups(1, 1, 1);
        }
    }
    if let Some(c) = &clock {
        c.stop(&mut enc);
    }
    enc.copy_buffer_to_buffer(&counter, 0, &read, 0, Some(4));
    let t0 = std::time::Instant::now();
    ctx.queue.submit(Some(enc.finish()));
    let _ = dev.poll(wgpu::PollType::wait_indefinitely());
    let host = t0.elapsed().as_secs_f64();
    if let Some(c) = clock.as_mut() {
        c.read(dev);
    }
    let value = read_back::<u32>(dev, &read).first().copied().unwrap_or(0);
    (host, clock.map(|c| c.seconds), value)
}
