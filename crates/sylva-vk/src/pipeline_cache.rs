//! Sylva's own persistent `VkPipelineCache`: one file per device, driver and shader build, so
//! that a second run on a machine (or a cluster sharing one folder) skips compiling the
//! ray-tracing pipeline.
//!
//! The file is `DIR/VENDOR-DEVICE-DRIVER-KEY.vkpc`, where `KEY` hashes the driver's
//! `pipelineCacheUUID` and the embedded SPIR-V, and `DIR` is [`CacheDir::Platform`]'s folder by
//! default. It holds a magic number, the BLAKE3 hash of the rest, then the driver's cache data,
//! whose `VkPipelineCacheHeaderVersionOne` must name this device before the driver sees it.
//! Nothing about the cache can fail a run: a missing file is a cold start, a corrupt, truncated
//! or foreign one is ignored with one note, and a folder that cannot be written gives one note.

use crate::shaders;
use ash::vk;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The first bytes of a cache file (version 1 of this layout).
const MAGIC: &[u8; 8] = b"SYLVAPC1";
/// Magic number and BLAKE3 hash.
const PREFIX: usize = MAGIC.len() + 32;
/// Bytes of `VkPipelineCacheHeaderVersionOne`.
const VK_HEADER: usize = 32;

/// Where the pipeline cache lives.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum CacheDir {
    /// `$SYLVA_CACHE_DIR` if set (empty: no cache), else the platform cache folder:
    /// `$XDG_CACHE_HOME/sylva`, else `~/.cache/sylva` (`~/Library/Caches/sylva` on macOS,
    /// `%LOCALAPPDATA%\sylva` on Windows).
    #[default]
    Platform,
    /// This folder (created when first written).
    At(PathBuf),
    /// No persistent cache: every pipeline is compiled.
    Off,
}

impl CacheDir {
    /// The folder this resolves to; `None` for no cache.
    pub fn resolve(&self) -> Option<PathBuf> {
        match self {
            CacheDir::At(p) => Some(p.clone()),
            CacheDir::Off => None,
            CacheDir::Platform => platform_dir(|k| std::env::var_os(k)),
        }
    }
}

/// The platform cache folder from environment lookup `env` (the XDG rule on Linux).
fn platform_dir(env: impl Fn(&str) -> Option<std::ffi::OsString>) -> Option<PathBuf> {
    if let Some(d) = env("SYLVA_CACHE_DIR") {
        return (!d.is_empty()).then(|| PathBuf::from(d));
    }
    let absolute = |k: &str| env(k).map(PathBuf::from).filter(|p| p.is_absolute());
    if cfg!(windows) {
        return absolute("LOCALAPPDATA").map(|p| p.join("sylva"));
    }
    if cfg!(target_os = "macos") {
        return absolute("HOME").map(|h| h.join("Library/Caches/sylva"));
    }
    absolute("XDG_CACHE_HOME")
        .map(|p| p.join("sylva"))
        .or_else(|| absolute("HOME").map(|h| h.join(".cache/sylva")))
}

/// What identifies a device's cache data: `VkPhysicalDeviceProperties`' IDs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct DeviceKey {
    pub vendor_id: u32,
    pub device_id: u32,
    pub driver_version: u32,
    pub uuid: [u8; vk::UUID_SIZE],
}

impl DeviceKey {
    /// The cache file's name for this device and the embedded shaders.
    fn file_name(&self) -> String {
        let mut h = blake3::Hasher::new();
        h.update(&self.uuid);
        for code in [
            shaders::PATH_RGEN,
            shaders::SKY_RMISS,
            shaders::SHADOW_RMISS,
            shaders::HIT_RCHIT,
        ] {
            h.update(&(code.len() as u64).to_le_bytes());
            h.update(code);
        }
        let key = h.finalize().to_hex();
        format!(
            "{:04x}-{:04x}-{:08x}-{}.vkpc",
            self.vendor_id,
            self.device_id,
            self.driver_version,
            &key[..16]
        )
    }
}

/// What the persistent pipeline cache did for a renderer.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct PipelineCacheReport {
    /// The cache file; `None` when the cache is off or no folder could be found.
    pub file: Option<PathBuf>,
    /// Bytes of driver cache data read from the file and handed to the driver (0: cold start).
    pub loaded_bytes: u64,
    /// Whether the file was (re)written after creating a pipeline.
    pub written: bool,
    /// At most one line per problem (a file ignored, a folder not writable); never an error.
    pub notes: Vec<String>,
}

/// The device's `VkPipelineCache`, seeded from and saved to the cache file.
pub(crate) struct PipelineCache {
    pub raw: vk::PipelineCache,
    /// The driver data last read or written, so that an unchanged cache is not rewritten.
    on_disk: Vec<u8>,
    report: PipelineCacheReport,
    device: ash::Device,
}

/// Why a cache file's bytes are not handed to the driver; `None` when they may be.
fn reject(bytes: &[u8], key: &DeviceKey) -> Option<&'static str> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Some("not a Sylva pipeline cache");
    }
    if bytes.len() < PREFIX + VK_HEADER {
        return Some("corrupt (truncated)");
    }
    let data = &bytes[PREFIX..];
    if blake3::hash(data).as_bytes() != &bytes[MAGIC.len()..PREFIX] {
        return Some("corrupt (checksum mismatch)");
    }
    let word = |i: usize| u32::from_le_bytes(data[4 * i..4 * i + 4].try_into().expect("4 bytes"));
    let header_size = word(0) as usize;
    if header_size < VK_HEADER || header_size > data.len() {
        return Some("corrupt (bad header size)");
    }
    if word(1) != vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32 {
        return Some("unknown header version");
    }
    if word(2) != key.vendor_id || word(3) != key.device_id || data[16..32] != key.uuid {
        return Some("made by another device or driver");
    }
    None
}

impl PipelineCache {
    /// Creates the cache for `device`, seeded from `dir`'s file for `key` when it is valid.
    /// Never fails for a reason of the file; only creating the Vulkan object can fail.
    pub fn open(
        device: &ash::Device,
        key: &DeviceKey,
        dir: Option<PathBuf>,
    ) -> crate::Result<PipelineCache> {
        let mut report = PipelineCacheReport {
            file: dir.map(|d| d.join(key.file_name())),
            ..PipelineCacheReport::default()
        };
        let mut seed = Vec::new();
        if let Some(file) = &report.file {
            match std::fs::read(file) {
                Ok(bytes) => match reject(&bytes, key) {
                    None => seed = bytes[PREFIX..].to_vec(),
                    Some(why) => report
                        .notes
                        .push(format!("pipeline cache {} ignored: {why}", file.display())),
                },
                // No file yet, or no folder (a folder that cannot be made is noted on save).
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
                    ) => {}
                Err(e) => report
                    .notes
                    .push(format!("pipeline cache {} not read: {e}", file.display())),
            }
        }
        let raw = match create(device, &seed) {
            Ok(c) => c,
            // A driver may still refuse data that passed the header check: start empty.
            Err(_) if !seed.is_empty() => {
                report
                    .notes
                    .push("pipeline cache refused by the driver: ignored".into());
                seed.clear();
                create(device, &[]).map_err(crate::error::vkr("vkCreatePipelineCache"))?
            }
            Err(r) => return Err(crate::Error::vk("vkCreatePipelineCache", r)),
        };
        report.loaded_bytes = seed.len() as u64;
        Ok(PipelineCache {
            raw,
            on_disk: seed,
            report,
            device: device.clone(),
        })
    }

    /// Writes the cache file if the driver's data changed (a pipeline was compiled): to a
    /// temporary file in the folder, then renamed over the file, so that processes sharing the
    /// folder read either the old file or the new one. A failure adds one note.
    pub fn save(&mut self) {
        let Some(file) = self.report.file.clone() else {
            return;
        };
        // SAFETY: the cache is a live object of this device, used from one thread.
        let data = match unsafe { self.device.get_pipeline_cache_data(self.raw) } {
            Ok(d) => d,
            Err(r) => {
                self.note_once(format!(
                    "pipeline cache not saved: vkGetPipelineCacheData {r}"
                ));
                return;
            }
        };
        if data == self.on_disk || data.len() < VK_HEADER {
            return;
        }
        match write_file(&file, &data) {
            Ok(()) => {
                self.report.written = true;
                self.on_disk = data;
            }
            Err(e) => self.note_once(format!(
                "pipeline cache not saved to {}: {e}",
                file.parent().unwrap_or(Path::new(".")).display()
            )),
        }
    }

    /// Adds `note` unless a save already failed (one line per run, not per pipeline).
    fn note_once(&mut self, note: String) {
        if !self.report.notes.iter().any(|n| n.contains("not saved")) {
            self.report.notes.push(note);
        }
    }

    /// What the cache did so far.
    pub fn report(&self) -> &PipelineCacheReport {
        &self.report
    }
}

fn create(device: &ash::Device, seed: &[u8]) -> std::result::Result<vk::PipelineCache, vk::Result> {
    let info = vk::PipelineCacheCreateInfo::default().initial_data(seed);
    // SAFETY: `seed` is empty or data whose header names this device (checked by `reject`).
    unsafe { device.create_pipeline_cache(&info, None) }
}

/// Writes `data` with the magic number and checksum to `file`, atomically.
fn write_file(file: &Path, data: &[u8]) -> std::io::Result<()> {
    let dir = file.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".sylva-")
        .suffix(".tmp")
        .tempfile_in(dir)?;
    tmp.write_all(MAGIC)?;
    tmp.write_all(blake3::hash(data).as_bytes())?;
    tmp.write_all(data)?;
    // Readable by every user of a shared folder (a temporary file starts as 0600).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    tmp.persist(file).map_err(|e| e.error)?;
    Ok(())
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        // SAFETY: the pipelines created with it were created already; nothing else uses it.
        unsafe { self.device.destroy_pipeline_cache(self.raw, None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::OsString;

    fn key() -> DeviceKey {
        DeviceKey {
            vendor_id: 0x10de,
            device_id: 0x2330,
            driver_version: 7,
            uuid: [3; 16],
        }
    }

    fn file_for(key: &DeviceKey, vendor: u32, data_len: usize) -> Vec<u8> {
        let mut data = Vec::new();
        for w in [32u32, 1, vendor, key.device_id] {
            data.extend_from_slice(&w.to_le_bytes());
        }
        data.extend_from_slice(&key.uuid);
        data.resize(data_len, 0xab);
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(blake3::hash(&data).as_bytes());
        bytes.extend_from_slice(&data);
        bytes
    }

    #[test]
    fn only_an_intact_file_of_this_device_is_accepted() {
        let k = key();
        assert_eq!(reject(&file_for(&k, k.vendor_id, 100), &k), None);
        let foreign = file_for(&k, 0x1002, 100);
        assert_eq!(
            reject(&foreign, &k),
            Some("made by another device or driver")
        );
        let mut flipped = file_for(&k, k.vendor_id, 100);
        flipped[90] ^= 1;
        assert_eq!(reject(&flipped, &k), Some("corrupt (checksum mismatch)"));
        let whole = file_for(&k, k.vendor_id, 100);
        assert_eq!(
            reject(&whole[..whole.len() - 1], &k),
            Some("corrupt (checksum mismatch)")
        );
        assert_eq!(reject(b"short", &k), Some("not a Sylva pipeline cache"));
        assert_eq!(
            reject(&whole[..PREFIX + 31], &k),
            Some("corrupt (truncated)")
        );
        let other_uuid = DeviceKey { uuid: [4; 16], ..k };
        assert_eq!(
            reject(&whole, &other_uuid),
            Some("made by another device or driver")
        );
    }

    #[test]
    fn the_name_tells_devices_drivers_and_uuids_apart() {
        let k = key();
        let names = [
            k.file_name(),
            DeviceKey { device_id: 1, ..k }.file_name(),
            DeviceKey {
                driver_version: 8,
                ..k
            }
            .file_name(),
            DeviceKey { uuid: [9; 16], ..k }.file_name(),
        ];
        for (i, a) in names.iter().enumerate() {
            assert!(a.starts_with("10de-") && a.ends_with(".vkpc"), "{a}");
            for b in &names[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }

    #[test]
    fn the_folder_follows_sylva_cache_dir_then_the_xdg_rule() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| OsString::from(v))
            }
        };
        assert_eq!(
            platform_dir(env(&[("SYLVA_CACHE_DIR", "/shared/c"), ("HOME", "/h")])),
            Some(PathBuf::from("/shared/c"))
        );
        assert_eq!(
            platform_dir(env(&[("SYLVA_CACHE_DIR", ""), ("HOME", "/h")])),
            None
        );
        if cfg!(all(unix, not(target_os = "macos"))) {
            assert_eq!(
                platform_dir(env(&[("XDG_CACHE_HOME", "/x"), ("HOME", "/h")])),
                Some(PathBuf::from("/x/sylva"))
            );
            // A relative XDG_CACHE_HOME is ignored, as the XDG rule says.
            assert_eq!(
                platform_dir(env(&[("XDG_CACHE_HOME", "rel"), ("HOME", "/h")])),
                Some(PathBuf::from("/h/.cache/sylva"))
            );
            assert_eq!(platform_dir(env(&[])), None);
        }
    }
}
