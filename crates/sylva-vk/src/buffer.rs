//! Buffers and acceleration structures: each wrapper holds `raw` and its allocation and frees
//! itself in `Drop`.

use crate::device::{fault, Context, Shared};
use crate::error::{vkr, Error, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// What to create: size, usage and where the memory lives.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BufferDesc {
    pub name: &'static str,
    pub size: u64,
    pub usage: vk::BufferUsageFlags,
    pub location: MemoryLocation,
}

impl BufferDesc {
    /// A device-local buffer with a device address (the default for everything the GPU reads).
    pub fn gpu_only(name: &'static str, size: u64, usage: vk::BufferUsageFlags) -> Self {
        BufferDesc {
            name,
            size,
            usage: usage | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS,
            location: MemoryLocation::GpuOnly,
        }
    }
    /// A host-visible buffer the CPU writes and the GPU copies from.
    pub fn upload(name: &'static str, size: u64) -> Self {
        BufferDesc {
            name,
            size,
            usage: vk::BufferUsageFlags::TRANSFER_SRC,
            location: MemoryLocation::CpuToGpu,
        }
    }
    /// A host-visible buffer the GPU copies into and the CPU reads.
    pub fn readback(name: &'static str, size: u64) -> Self {
        BufferDesc {
            name,
            size,
            usage: vk::BufferUsageFlags::TRANSFER_DST,
            location: MemoryLocation::GpuToCpu,
        }
    }
}

/// A buffer and its memory.
pub(crate) struct Buffer {
    pub raw: vk::Buffer,
    pub size: u64,
    /// Device address (0 without SHADER_DEVICE_ADDRESS usage).
    pub address: u64,
    allocation: Option<Allocation>,
    device_local: bool,
    shared: Arc<Shared>,
}

impl Context {
    /// Creates a buffer of `desc.size` bytes (at least 4).
    ///
    /// # Errors
    /// [`Error::OutOfMemory`] when the memory is exhausted, or another allocation error.
    pub fn create_buffer(&self, desc: BufferDesc) -> Result<Buffer> {
        let size = desc.size.max(4);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: a valid create info for this device.
        let raw = unsafe { self.device.create_buffer(&info, None) }.map_err(|r| {
            if r == vk::Result::ERROR_OUT_OF_DEVICE_MEMORY {
                Error::OutOfMemory {
                    what: desc.name.into(),
                    bytes: size,
                }
            } else {
                Error::vk("vkCreateBuffer", r)
            }
        })?;
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { self.device.get_buffer_memory_requirements(raw) };
        let allocated = {
            let mut guard = self
                .shared
                .allocator
                .lock()
                .expect("allocator lock poisoned");
            let allocator = guard
                .as_mut()
                .expect("allocator alive while the context is");
            allocator.allocate(&AllocationCreateDesc {
                name: desc.name,
                requirements,
                location: desc.location,
                linear: true,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
        };
        let allocation = match allocated {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the buffer has no memory bound and is not in use.
                unsafe { self.device.destroy_buffer(raw, None) };
                return Err(match e {
                    gpu_allocator::AllocationError::OutOfMemory => Error::OutOfMemory {
                        what: desc.name.into(),
                        bytes: size,
                    },
                    other => Error::Allocation {
                        what: desc.name.into(),
                        message: other.to_string(),
                    },
                });
            }
        };
        let device_local = desc.location == MemoryLocation::GpuOnly;
        // From here `buffer`'s Drop releases both the buffer and the memory.
        let mut buffer = Buffer {
            raw,
            size,
            address: 0,
            allocation: Some(allocation),
            device_local,
            shared: self.shared.clone(),
        };
        {
            let mut m = self
                .shared
                .memory
                .lock()
                .expect("memory counter lock poisoned");
            let bytes = requirements.size;
            if device_local {
                m.device += bytes;
                m.device_peak = m.device_peak.max(m.device);
            } else {
                m.host += bytes;
            }
        }
        let a = buffer.allocation.as_ref().expect("just set");
        // SAFETY: the allocation satisfies `requirements` of this buffer and is unbound.
        unsafe {
            self.device
                .bind_buffer_memory(raw, a.memory(), a.offset())
                .map_err(vkr("vkBindBufferMemory"))?;
        }
        if desc
            .usage
            .contains(vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS)
        {
            let info = vk::BufferDeviceAddressInfo::default().buffer(raw);
            // SAFETY: the buffer has SHADER_DEVICE_ADDRESS usage and bound memory.
            buffer.address = unsafe { self.device.get_buffer_device_address(&info) };
        }
        Ok(buffer)
    }

    /// The render's first allocation: fails with [`Error::OutOfMemory`] under the injected
    /// fault `SYLVA_VK_FAULT=oom`.
    pub fn create_buffer_checked(&self, desc: BufferDesc) -> Result<Buffer> {
        if fault("oom") {
            return Err(Error::OutOfMemory {
                what: format!("{} (injected by SYLVA_VK_FAULT=oom)", desc.name),
                bytes: desc.size,
            });
        }
        self.create_buffer(desc)
    }

    /// A device-local buffer holding `data`, uploaded through a staging buffer.
    pub fn upload_buffer(
        &self,
        name: &'static str,
        data: &[u8],
        usage: vk::BufferUsageFlags,
    ) -> Result<Buffer> {
        let dst = self.create_buffer_checked(BufferDesc::gpu_only(
            name,
            data.len() as u64,
            usage | vk::BufferUsageFlags::TRANSFER_DST,
        ))?;
        if data.is_empty() {
            return Ok(dst);
        }
        let mut staging = self.create_buffer(BufferDesc::upload("staging", data.len() as u64))?;
        staging.write(0, data);
        self.submit_and_wait("upload", |cmd| {
            let region = [vk::BufferCopy::default().size(data.len() as u64)];
            // SAFETY: both buffers are alive, large enough and idle.
            unsafe {
                self.device
                    .cmd_copy_buffer(cmd, staging.raw, dst.raw, &region);
                let barrier = [vk::MemoryBarrier::default()
                    .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                    .dst_access_mask(vk::AccessFlags::MEMORY_READ)];
                self.device.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::TRANSFER,
                    vk::PipelineStageFlags::ALL_COMMANDS,
                    vk::DependencyFlags::empty(),
                    &barrier,
                    &[],
                    &[],
                );
            }
        })?;
        Ok(dst)
    }
}

impl Buffer {
    /// Copies `data` into a host-visible buffer at byte `offset`.
    pub fn write(&mut self, offset: usize, data: &[u8]) {
        let slice = self
            .allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .expect("write is called only on host-visible buffers");
        slice[offset..offset + data.len()].copy_from_slice(data);
    }

    /// The contents of a host-visible buffer.
    pub fn read(&self) -> &[u8] {
        self.allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .expect("read is called only on host-visible buffers")
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: buffers are dropped only after the work using them completed (every
        // submission is waited on), and before the allocator and device (Context::drop).
        unsafe { self.shared.device.destroy_buffer(self.raw, None) };
        if let Some(a) = self.allocation.take() {
            let bytes = a.size();
            if let Ok(mut guard) = self.shared.allocator.lock() {
                if let Some(allocator) = guard.as_mut() {
                    let _ = allocator.free(a);
                }
            }
            if let Ok(mut m) = self.shared.memory.lock() {
                if self.device_local {
                    m.device = m.device.saturating_sub(bytes);
                } else {
                    m.host = m.host.saturating_sub(bytes);
                }
            }
        }
    }
}

/// An acceleration structure and the buffer holding it.
pub(crate) struct Accel {
    pub raw: vk::AccelerationStructureKHR,
    pub address: u64,
    pub buffer: Buffer,
    loader: ash::khr::acceleration_structure::Device,
}

impl Context {
    /// Creates an acceleration structure of `ty` in a new buffer of `size` bytes.
    pub fn create_accel(
        &self,
        ty: vk::AccelerationStructureTypeKHR,
        size: u64,
        name: &'static str,
    ) -> Result<Accel> {
        let buffer = self.create_buffer(BufferDesc::gpu_only(
            name,
            size,
            vk::BufferUsageFlags::ACCELERATION_STRUCTURE_STORAGE_KHR,
        ))?;
        let info = vk::AccelerationStructureCreateInfoKHR::default()
            .buffer(buffer.raw)
            .offset(0)
            .size(size)
            .ty(ty);
        // SAFETY: the buffer has ACCELERATION_STRUCTURE_STORAGE usage and `size` bytes.
        let raw = unsafe { self.accel.create_acceleration_structure(&info, None) }
            .map_err(vkr("vkCreateAccelerationStructureKHR"))?;
        let addr_info =
            vk::AccelerationStructureDeviceAddressInfoKHR::default().acceleration_structure(raw);
        // SAFETY: `raw` is a live acceleration structure of this device.
        let address = unsafe {
            self.accel
                .get_acceleration_structure_device_address(&addr_info)
        };
        Ok(Accel {
            raw,
            address,
            buffer,
            loader: self.accel.clone(),
        })
    }
}

impl Drop for Accel {
    fn drop(&mut self) {
        // SAFETY: no submitted work uses the structure any more (every submission is waited
        // on); its buffer is freed after this, by field drop order.
        unsafe { self.loader.destroy_acceleration_structure(self.raw, None) };
    }
}
