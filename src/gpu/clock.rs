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

impl Clock {
    /// A clock on `device` (which must have been opened with timestamp queries).
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Clock {
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        Clock {
            set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("rbc.clock"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            }),
            resolve: buffer(
                "rbc.clock.resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            read: buffer(
                "rbc.clock.read",
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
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
        self.read.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        let ticks: Vec<u64> = self
            .read
            .slice(..)
            .get_mapped_range()
            .map(|m| bytemuck::cast_slice::<u8, u64>(&m).to_vec())
            .unwrap_or_default();
        self.read.unmap();
        if let [a, b] = ticks[..] {
            self.seconds += b.saturating_sub(a) as f64 * self.period_ns * 1e-9;
        }
    }
}
