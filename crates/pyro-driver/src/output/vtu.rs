//! ParaView output: one VTK XML UnstructuredGrid (`.vtu`) per particle frame, plus a `.pvd`
//! collection that maps simulation time to frame files.
//!
//! Arrays are inline base64 ("binary") rather than ASCII because that keeps f64 bit-exact and
//! is far smaller, while each frame stays one self-contained, well-formed XML document (the
//! "appended raw" layout is smaller still but is not valid XML and is awkward to inspect).
//! Both file kinds are written to `<path>.tmp` and renamed, so a viewer polling a running
//! simulation, or a crash mid-write, never sees a half-written file.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Point data of one particle frame. Positions are always 3-component (2D callers pad z = 0).
///
/// Values are stored bit-exactly in whatever units the caller uses (the simulator works in SI:
/// positions in m, velocity in m/s, density in kg/m^3, pressure in Pa); no units are recorded.
pub struct Frame<'a> {
    /// Particle positions `[x, y, z]`, one per particle; defines the particle count.
    pub positions: &'a [[f64; 3]],
    /// Named 3-component Float64 point arrays, e.g. `("velocity", ..)`.
    pub vectors: Vec<(&'a str, &'a [[f64; 3]])>,
    /// Named Float64 point arrays, e.g. `("density", ..)`, `("pressure", ..)`.
    pub scalars: Vec<(&'a str, &'a [f64])>,
    /// Named Int32 point arrays, e.g. `("material", ..)`, `("kind", ..)`.
    pub integers: Vec<(&'a str, &'a [i32])>,
}

/// Writes a VTK XML UnstructuredGrid (.vtu), one VTK_VERTEX cell per particle, every array
/// `format="binary"` (inline base64, header_type="UInt64", byte_order="LittleEndian", each
/// DataArray is base64 of [u64 byte count][raw little-endian data]). Float64 for positions/vectors/
/// scalars, Int32 for integers, Int64 for connectivity/offsets, UInt8 for types.
/// Writes to `path.tmp` first then renames (atomic). Errors if any array length != positions.len().
pub fn write_vtu(path: &Path, frame: &Frame) -> io::Result<()> {
    let n = frame.positions.len();
    let lengths = (frame.vectors.iter().map(|(name, a)| (*name, a.len())))
        .chain(frame.scalars.iter().map(|(name, a)| (*name, a.len())))
        .chain(frame.integers.iter().map(|(name, a)| (*name, a.len())));
    for (name, len) in lengths {
        if len != n {
            // Checked before touching the filesystem so a bad frame leaves nothing behind.
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("point array {name:?} has {len} entries, expected {n} (one per particle)"),
            ));
        }
    }
    write_atomically(path, |w| write_vtu_body(w, frame))
}

fn write_vtu_body(w: &mut impl Write, frame: &Frame) -> io::Result<()> {
    let n = frame.positions.len();
    // The Scalars/Vectors attributes only pick ParaView's default colouring arrays.
    let mut active = String::new();
    if let Some((name, _)) = frame.scalars.first() {
        active += &format!(r#" Scalars="{}""#, xml_escape(name));
    }
    if let Some((name, _)) = frame.vectors.first() {
        active += &format!(r#" Vectors="{}""#, xml_escape(name));
    }
    writeln!(
        w,
        r#"<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
<UnstructuredGrid>
<Piece NumberOfPoints="{n}" NumberOfCells="{n}">
<PointData{active}>"#
    )?;
    for (name, v) in &frame.vectors {
        data_array(
            w,
            "Float64",
            name,
            3,
            v.iter().flatten().map(|x| x.to_le_bytes()),
        )?;
    }
    for (name, s) in &frame.scalars {
        data_array(w, "Float64", name, 1, s.iter().map(|x| x.to_le_bytes()))?;
    }
    for (name, s) in &frame.integers {
        data_array(w, "Int32", name, 1, s.iter().map(|x| x.to_le_bytes()))?;
    }
    writeln!(w, "</PointData>\n<Points>")?;
    let pos = frame.positions.iter().flatten().map(|x| x.to_le_bytes());
    data_array(w, "Float64", "Points", 3, pos)?;
    // ParaView draws nothing for points without cells, so each particle gets a VTK_VERTEX
    // (type 1) cell; that also keeps cell-based filters working on particles.
    writeln!(w, "</Points>\n<Cells>")?;
    let n = n as i64;
    data_array(w, "Int64", "connectivity", 1, (0..n).map(i64::to_le_bytes))?;
    data_array(w, "Int64", "offsets", 1, (1..=n).map(i64::to_le_bytes))?;
    data_array(w, "UInt8", "types", 1, (0..n).map(|_| [1u8]))?;
    writeln!(w, "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>")
}

/// One binary DataArray: base64 of the little-endian elements behind a UInt64 byte count.
fn data_array<const N: usize>(
    w: &mut impl Write,
    ty: &str,
    name: &str,
    comps: usize,
    elems: impl Iterator<Item = [u8; N]>,
) -> io::Result<()> {
    let mut blob = Vec::with_capacity(8 + N * elems.size_hint().0);
    blob.extend_from_slice(&[0; 8]);
    elems.for_each(|e| blob.extend_from_slice(&e));
    let bytes = (blob.len() - 8) as u64;
    blob[..8].copy_from_slice(&bytes.to_le_bytes());
    let name = xml_escape(name);
    let comps = match comps {
        1 => String::new(),
        c => format!(r#" NumberOfComponents="{c}""#),
    };
    let data = base64_encode(&blob);
    writeln!(
        w,
        "<DataArray type=\"{ty}\" Name=\"{name}\"{comps} format=\"binary\">\n{data}\n</DataArray>"
    )
}

const BASE64_ALPHABET: &[u8; 64] =
    b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 (RFC 4648) with '=' padding.
fn base64_encode(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let byte = |i: usize| u32::from(chunk.get(i).copied().unwrap_or(0));
        let v = (byte(0) << 16) | (byte(1) << 8) | byte(2);
        // A chunk of k input bytes yields k + 1 significant sextets; the rest is padding.
        for i in 0..4 {
            let sextet = (v >> (18 - 6 * i)) & 63;
            out.push(if i <= chunk.len() {
                BASE64_ALPHABET[sextet as usize] as char
            } else {
                '='
            });
        }
    }
    out
}

fn xml_escape(s: &str) -> String {
    // "&" first, so the entities introduced below are not escaped a second time.
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

fn xml_unescape(s: &str) -> String {
    // "&amp;" last, so "&amp;lt;" decodes to the literal "&lt;" it came from.
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

fn write_atomically(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        body(&mut w)?;
        let file = w.into_inner().map_err(io::IntoInnerError::into_error)?;
        // Without the sync a crash could leave the renamed file empty on some filesystems,
        // which would defeat resuming from the .pvd.
        file.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// A ParaView .pvd time-series collection, rewritten atomically (tmp + rename) on every push.
#[derive(Debug, Clone)]
pub struct PvdCollection {
    path: PathBuf,
    /// (simulation time in s, frame file path relative to the .pvd's directory)
    entries: Vec<(f64, String)>,
}

impl PvdCollection {
    /// An empty collection that will live at `path`; nothing is written until the first push.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self {
            path: path.into(),
            entries: Vec::new(),
        }
    }

    /// Reads a collection this module wrote earlier (for resuming a run); unknown/garbled
    /// content -> io::Error InvalidData.
    pub fn load(path: impl Into<PathBuf>) -> io::Result<Self> {
        let path = path.into();
        let text = fs::read_to_string(&path)?;
        let bad = |why: &str| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: {why}", path.display()),
            )
        };
        // Requiring the closing tag also rejects a file truncated by a foreign writer.
        if !text.contains(r#"<VTKFile type="Collection""#) || !text.contains("</Collection>") {
            return Err(bad("not a PVD collection"));
        }
        let mut entries = Vec::new();
        for rest in text.split("<DataSet").skip(1) {
            let (tag, _) = rest
                .split_once("/>")
                .ok_or_else(|| bad("unterminated DataSet"))?;
            let time = attribute(tag, "timestep")
                .and_then(|t| t.parse::<f64>().ok())
                .ok_or_else(|| bad("DataSet without a valid timestep"))?;
            let file = attribute(tag, "file").ok_or_else(|| bad("DataSet without a file"))?;
            entries.push((time, xml_unescape(file)));
        }
        Ok(Self { path, entries })
    }

    /// Drops entries with time > t (a resumed run rewrites frames after its checkpoint).
    /// Only the in-memory list changes; the file catches up on the next push.
    pub fn retain_until(&mut self, t: f64) {
        self.entries.retain(|&(time, _)| time <= t);
    }

    /// Appends `(time` in s, `file` relative to the .pvd's directory) and rewrites the file.
    /// On failure the entry is dropped again so memory never claims more than the disk holds.
    pub fn push(&mut self, time: f64, file: &str) -> io::Result<()> {
        if !time.is_finite() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "non-finite pvd time",
            ));
        }
        self.entries.push((time, file.to_owned()));
        let entries = &self.entries;
        let result = write_atomically(&self.path, |w| {
            let head = r#"<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">"#;
            writeln!(w, "<?xml version=\"1.0\"?>\n{head}\n<Collection>")?;
            for (t, f) in entries {
                // `{}` on f64 prints the shortest string that parses back to the same bits.
                let f = xml_escape(f);
                writeln!(
                    w,
                    r#"<DataSet timestep="{t}" group="" part="0" file="{f}"/>"#
                )?;
            }
            writeln!(w, "</Collection>\n</VTKFile>")
        });
        if result.is_err() {
            self.entries.pop();
        }
        result
    }

    /// (time in s, relative file) pairs in push order.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }
}

/// Value of `name="..."` inside one tag; the leading space stops `file` matching `somefile`.
fn attribute<'t>(tag: &'t str, name: &str) -> Option<&'t str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base64_decode(s: &str) -> Vec<u8> {
        let sextet = |c: u8| {
            BASE64_ALPHABET
                .iter()
                .position(|&a| a == c)
                .expect("base64") as u32
        };
        assert_eq!(s.len() % 4, 0, "padded base64 comes in quads");
        let mut out = Vec::new();
        for quad in s.as_bytes().chunks(4) {
            let pad = quad.iter().filter(|&&c| c == b'=').count();
            let v = quad.iter().fold(0u32, |acc, &c| {
                (acc << 6) | if c == b'=' { 0 } else { sextet(c) }
            });
            out.extend_from_slice(&[(v >> 16) as u8, (v >> 8) as u8, v as u8][..3 - pad]);
        }
        out
    }

    /// Payload bytes of the DataArray called `name`, with the UInt64 size header verified.
    fn array_bytes(xml: &str, name: &str) -> Vec<u8> {
        let at = xml
            .find(&format!(r#"Name="{name}""#))
            .expect("array present");
        let start = at + xml[at..].find('>').unwrap() + 1;
        let end = start + xml[start..].find("</DataArray>").unwrap();
        let raw = base64_decode(xml[start..end].trim());
        let len = u64::from_le_bytes(raw[..8].try_into().unwrap()) as usize;
        assert_eq!(len, raw.len() - 8, "size header of {name}");
        raw[8..].to_vec()
    }

    /// Little-endian words of `b`; f64 data is read as u64 bits so -0.0 etc. compare exactly.
    fn words<const N: usize, T>(b: &[u8], from_le: fn([u8; N]) -> T) -> Vec<T> {
        b.chunks_exact(N)
            .map(|c| from_le(c.try_into().unwrap()))
            .collect()
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn scratch_dir(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("pyro_vtu_{}_{tag}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn frame_round_trips_exactly() {
        let dir = scratch_dir("roundtrip");
        let pos = [[0.1, 0.2, 0.3], [-0.0, 1e-300, f64::MAX], [1.0; 3]];
        let vel = [[1.5, -2.5, 0.0], [f64::MIN_POSITIVE, 3.0, 7.0], [1e10; 3]];
        let rho = [1000.0, 999.999_999_9, 1.225];
        let mat = [0, -7, i32::MAX];
        let frame = Frame {
            positions: &pos,
            vectors: vec![("velocity", &vel)],
            scalars: vec![("density", &rho)],
            integers: vec![("material", &mat)],
        };
        let path = dir.join("frame_0001.vtu");
        write_vtu(&path, &frame).unwrap();
        let xml = fs::read_to_string(&path).unwrap();
        assert!(xml.contains(r#"header_type="UInt64""#));
        assert!(xml.contains(r#"<Piece NumberOfPoints="3" NumberOfCells="3">"#));
        assert!(xml.contains(r#"<PointData Scalars="density" Vectors="velocity">"#));
        assert!(xml.contains(r#"Name="velocity" NumberOfComponents="3""#));

        let read = |name: &str| words(&array_bytes(&xml, name), u64::from_le_bytes);
        assert_eq!(read("Points"), bits(pos.as_flattened()));
        assert_eq!(read("velocity"), bits(vel.as_flattened()));
        assert_eq!(read("density"), bits(&rho));
        let material = words(&array_bytes(&xml, "material"), i32::from_le_bytes);
        assert_eq!(material, mat);
        assert_eq!(read("connectivity"), [0, 1, 2]);
        assert_eq!(read("offsets"), [1, 2, 3]);
        assert_eq!(array_bytes(&xml, "types"), [1, 1, 1]);
        assert!(!dir.join("frame_0001.vtu.tmp").exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn base64_known_vectors() {
        let plain = ["", "f", "fo", "foo", "foobar"];
        let encoded = ["", "Zg==", "Zm8=", "Zm9v", "Zm9vYmFy"];
        for (plain, encoded) in plain.into_iter().zip(encoded) {
            assert_eq!(base64_encode(plain.as_bytes()), encoded);
            assert_eq!(base64_decode(encoded), plain.as_bytes());
        }
    }

    #[test]
    fn length_mismatch_errors_and_writes_nothing() {
        let dir = scratch_dir("mismatch");
        let pos = [[0.0; 3]; 3];
        let short = [1.0, 2.0];
        let frame = Frame {
            positions: &pos,
            vectors: vec![],
            scalars: vec![("pressure", &short)],
            integers: vec![],
        };
        let path = dir.join("bad.vtu");
        let err = write_vtu(&path, &frame).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert!(!path.exists() && !dir.join("bad.vtu.tmp").exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn pvd_push_load_retain() {
        let dir = scratch_dir("pvd");
        let path = dir.join("run.pvd");
        let mut pvd = PvdCollection::new(&path);
        assert!(!path.exists(), "new() must not write");
        pvd.push(0.0, "frames/f_0000.vtu").unwrap();
        pvd.push(0.1, "frames/f_0001.vtu").unwrap();
        pvd.push(0.30000000000000004, "f/a&b<\"'c'\">.vtu").unwrap();
        pvd.push(1e-12, "frames/tiny.vtu").unwrap();

        let loaded = PvdCollection::load(&path).unwrap();
        assert_eq!(loaded.entries(), pvd.entries());

        let mut resumed = loaded;
        resumed.retain_until(0.1);
        let times: Vec<f64> = resumed.entries().iter().map(|e| e.0).collect();
        assert_eq!(times, [0.0, 0.1, 1e-12]);
        resumed.push(0.2, "frames/f_0002.vtu").unwrap();
        let reloaded = PvdCollection::load(&path).unwrap();
        assert_eq!(reloaded.entries(), resumed.entries());
        assert_eq!(reloaded.entries().len(), 4);

        let garbage = dir.join("garbage.pvd");
        let rejected = |text: &str| {
            fs::write(&garbage, text).unwrap();
            PvdCollection::load(&garbage).unwrap_err().kind() == io::ErrorKind::InvalidData
        };
        assert!(rejected("hello <DataSet timestep=\"x\"/> world"));
        let text = fs::read_to_string(&path).unwrap();
        assert!(rejected(
            &text.replace(r#"timestep="0.2""#, r#"timestep="zero""#)
        ));
        assert!(rejected(&text[..text.len() / 2]));
        fs::remove_dir_all(&dir).unwrap();
    }
}
