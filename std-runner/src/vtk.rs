//! VTK XML files as ParaView reads them: the data of every array appended after the XML
//! header as raw little-endian bytes (`<AppendedData encoding="raw">`), each block led by
//! a `UInt64` byte count (`header_type="UInt64"`), or zlib-compressed in VTK's blocked
//! layout; and `.pvd` collections that give each file of a time series its time.
//!
//! The layout of one appended block (offsets count from the byte after the `_` that
//! opens the appended section):
//! * uncompressed: `u64` n, then the n bytes of the array;
//! * zlib: `u64` blocks b, `u64` block size s (32 KiB), `u64` size of the last block
//!   (0 when it is full), b × `u64` compressed sizes, then the b zlib streams, block k
//!   holding bytes k·s .. of the array.

use crate::io::{at, write_atomically, IoError};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// Uncompressed bytes per zlib block (VTK's default).
pub const BLOCK_SIZE: usize = 32 * 1024;

/// How the appended arrays are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compression {
    /// Raw bytes.
    None,
    /// zlib, in blocks of [`BLOCK_SIZE`] bytes.
    Zlib,
}

/// One data array: its VTK type, name, components per tuple and little-endian bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    /// VTK type name (`Float64`, `Int64`, `UInt32`, `UInt8`, ...).
    pub kind: &'static str,
    /// Name (`Points` arrays may have any).
    pub name: String,
    /// Components per tuple.
    pub components: usize,
    /// Tuples.
    pub tuples: usize,
    /// The values, little-endian.
    pub bytes: Vec<u8>,
}

impl Array {
    /// Float64 values, `components` per tuple.
    pub fn f64(name: &str, components: usize, values: &[f64]) -> Array {
        Array::of("Float64", name, components, values.len(), |b| {
            values.iter().for_each(|v| b.extend(v.to_le_bytes()))
        })
    }
    /// Float64 3-vectors.
    pub fn vec3(name: &str, values: &[[f64; 3]]) -> Array {
        Array::of("Float64", name, 3, 3 * values.len(), |b| {
            values
                .iter()
                .flatten()
                .for_each(|v| b.extend(v.to_le_bytes()))
        })
    }
    /// Int64 values.
    pub fn i64(name: &str, components: usize, values: &[i64]) -> Array {
        Array::of("Int64", name, components, values.len(), |b| {
            values.iter().for_each(|v| b.extend(v.to_le_bytes()))
        })
    }
    /// UInt32 values.
    pub fn u32(name: &str, values: &[u32]) -> Array {
        Array::of("UInt32", name, 1, values.len(), |b| {
            values.iter().for_each(|v| b.extend(v.to_le_bytes()))
        })
    }
    /// UInt8 values.
    pub fn u8(name: &str, values: &[u8]) -> Array {
        Array::of("UInt8", name, 1, values.len(), |b| {
            b.extend_from_slice(values)
        })
    }

    fn of(
        kind: &'static str,
        name: &str,
        components: usize,
        values: usize,
        fill: impl FnOnce(&mut Vec<u8>),
    ) -> Array {
        let mut bytes = Vec::new();
        fill(&mut bytes);
        Array {
            kind,
            name: name.to_string(),
            components,
            tuples: values / components.max(1),
            bytes,
        }
    }
}

/// A VTK XML file being put together: the XML text and the appended section.
pub struct XmlFile {
    kind: &'static str,
    compression: Compression,
    xml: String,
    appended: Vec<u8>,
}

impl XmlFile {
    /// A file of dataset type `kind` (`UnstructuredGrid`, `PolyData`, `ImageData`,
    /// `RectilinearGrid`) whose dataset element has the attributes `attributes`
    /// (e.g. `WholeExtent="..."`; empty for the unstructured types).
    pub fn new(kind: &'static str, attributes: &str, compression: Compression) -> XmlFile {
        let compressor = match compression {
            Compression::None => "",
            Compression::Zlib => " compressor=\"vtkZLibDataCompressor\"",
        };
        let mut xml = String::from("<?xml version=\"1.0\"?>\n");
        let _ = writeln!(
            xml,
            "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\"{compressor}>"
        );
        let sep = if attributes.is_empty() { "" } else { " " };
        let _ = writeln!(xml, "<{kind}{sep}{attributes}>");
        XmlFile {
            kind,
            compression,
            xml,
            appended: Vec::new(),
        }
    }

    /// Add XML text as it is (an opening or closing element).
    pub fn tag(&mut self, text: &str) {
        self.xml.push_str(text);
        self.xml.push('\n');
    }

    /// The dataset's time as field data `TimeValue` (what ParaView shows as the time of
    /// a file read alone).
    pub fn time_value(&mut self, t: f64) {
        self.tag("<FieldData>");
        let mut a = Array::f64("TimeValue", 1, &[t]);
        a.tuples = 1;
        self.array_with(&a, " NumberOfTuples=\"1\"");
        self.tag("</FieldData>");
    }

    /// Add an array: its `<DataArray>` element here, its bytes to the appended section.
    pub fn array(&mut self, a: &Array) {
        self.array_with(a, "");
    }

    fn array_with(&mut self, a: &Array, extra: &str) {
        let _ = writeln!(
            self.xml,
            "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"{extra} \
             format=\"appended\" offset=\"{}\"/>",
            a.kind,
            a.name,
            a.components,
            self.appended.len()
        );
        match self.compression {
            Compression::None => {
                self.appended.extend((a.bytes.len() as u64).to_le_bytes());
                self.appended.extend_from_slice(&a.bytes);
            }
            Compression::Zlib => zlib_block(&a.bytes, &mut self.appended),
        }
    }

    /// The whole file.
    pub fn finish(mut self) -> Vec<u8> {
        let _ = writeln!(self.xml, "</{}>", self.kind);
        self.xml.push_str("<AppendedData encoding=\"raw\">\n_");
        let mut out = self.xml.into_bytes();
        out.extend_from_slice(&self.appended);
        out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
        out
    }
}

/// Append `bytes` zlib-compressed in VTK's blocked layout (module documentation).
fn zlib_block(bytes: &[u8], out: &mut Vec<u8>) {
    let blocks: Vec<Vec<u8>> = bytes
        .chunks(BLOCK_SIZE)
        .map(|chunk| {
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
            z.write_all(chunk).expect("writing to memory");
            z.finish().expect("writing to memory")
        })
        .collect();
    out.extend((blocks.len() as u64).to_le_bytes());
    out.extend((BLOCK_SIZE as u64).to_le_bytes());
    out.extend(((bytes.len() % BLOCK_SIZE) as u64).to_le_bytes());
    for b in &blocks {
        out.extend((b.len() as u64).to_le_bytes());
    }
    for b in &blocks {
        out.extend_from_slice(b);
    }
}

/// One file of a time series: its time (s) and its name relative to the `.pvd`.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Simulated time, s.
    pub time: f64,
    /// File name, relative to the collection.
    pub file: String,
}

/// The `.pvd` collection of `frames` (in the order given).
pub fn pvd(frames: &[Frame]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" \
         byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for f in frames {
        // `{:?}` of an f64 is its shortest round-trip decimal, always with a point or
        // exponent: the exact time.
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{:?}\" group=\"\" part=\"0\" file=\"{}\"/>",
            f.time, f.file
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

/// Write the collection of `frames` to `path` atomically (an interrupted run leaves a
/// complete index of the frames written before).
pub fn write_pvd(path: &Path, frames: &[Frame]) -> Result<(), IoError> {
    write_atomically(path, pvd(frames).as_bytes())
}

/// The frames of a collection written by [`pvd`] (an absent file: none). A line that is
/// not one of its `<DataSet .../>` elements is skipped.
pub fn read_pvd(path: &Path) -> Result<Vec<Frame>, IoError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(at(path)(e)),
    };
    let attr = |line: &str, name: &str| -> Option<String> {
        let key = format!(" {name}=\"");
        let from = line.find(&key)? + key.len();
        let len = line[from..].find('"')?;
        Some(line[from..from + len].to_string())
    };
    Ok(text
        .lines()
        .filter(|l| l.trim_start().starts_with("<DataSet"))
        .filter_map(|l| {
            Some(Frame {
                time: attr(l, "timestep")?.parse().ok()?,
                file: attr(l, "file")?,
            })
        })
        .collect())
}

/// Put `frame` into `frames` (replacing one of the same file) and keep them in time
/// order (files of equal time in the order added).
pub fn add_frame(frames: &mut Vec<Frame>, frame: Frame) {
    frames.retain(|f| f.file != frame.file);
    let at = frames.partition_point(|f| f.time <= frame.time);
    frames.insert(at, frame);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read as _;

    /// The offset attribute of each `<DataArray>` of `xml`, in order.
    fn offsets(xml: &str) -> Vec<usize> {
        xml.lines()
            .filter_map(|l| {
                let from = l.find("offset=\"")? + 8;
                let len = l[from..].find('"')?;
                l[from..from + len].parse().ok()
            })
            .collect()
    }

    /// The appended section of a file: the bytes after `_`, up to the closing text.
    fn appended(file: &[u8]) -> (&str, &[u8]) {
        let start = file.windows(2).position(|w| w == b"\n_").unwrap() + 2;
        let end = file.len() - b"\n</AppendedData>\n</VTKFile>\n".len();
        (
            std::str::from_utf8(&file[..start]).unwrap(),
            &file[start..end],
        )
    }

    fn u64_at(b: &[u8], at: usize) -> u64 {
        u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
    }

    #[test]
    fn raw_blocks_are_a_byte_count_and_the_bytes_at_their_offsets() {
        let mut f = XmlFile::new("PolyData", "", Compression::None);
        let a = Array::f64("a", 1, &[1.5, -2.0]);
        let b = Array::u32("b", &[7, 8, 9]);
        f.array(&a);
        f.array(&b);
        let bytes = f.finish();
        let (xml, data) = appended(&bytes);
        assert!(xml.contains("header_type=\"UInt64\""));
        assert!(!xml.contains("compressor"));
        assert_eq!(offsets(xml), vec![0, 8 + 16]);
        assert_eq!(u64_at(data, 0), 16);
        assert_eq!(f64::from_le_bytes(data[8..16].try_into().unwrap()), 1.5);
        assert_eq!(f64::from_le_bytes(data[16..24].try_into().unwrap()), -2.0);
        assert_eq!(u64_at(data, 24), 12);
        assert_eq!(&data[32..36], &7u32.to_le_bytes());
        assert_eq!(data.len(), 24 + 8 + 12);
    }

    #[test]
    fn zlib_blocks_hold_vtks_header_and_inflate_to_the_array() {
        // Three blocks: two full ones and a partial last one.
        let values: Vec<f64> = (0..(2 * BLOCK_SIZE / 8 + 5)).map(|k| k as f64).collect();
        let a = Array::f64("v", 1, &values);
        let mut f = XmlFile::new("UnstructuredGrid", "", Compression::Zlib);
        f.array(&a);
        f.array(&Array::u8("empty", &[]));
        let bytes = f.finish();
        let (xml, data) = appended(&bytes);
        assert!(xml.contains("compressor=\"vtkZLibDataCompressor\""));
        assert_eq!(u64_at(data, 0), 3);
        assert_eq!(u64_at(data, 8), BLOCK_SIZE as u64);
        assert_eq!(u64_at(data, 16), 40);
        let sizes: Vec<usize> = (0..3).map(|k| u64_at(data, 24 + 8 * k) as usize).collect();
        let mut at = 48;
        let mut inflated = Vec::new();
        for s in &sizes {
            let mut z = flate2::read::ZlibDecoder::new(&data[at..at + s]);
            z.read_to_end(&mut inflated).unwrap();
            at += s;
        }
        assert_eq!(inflated, a.bytes);
        // The empty array: no blocks, its header right after the first array's data.
        assert_eq!(offsets(xml), vec![0, at]);
        assert_eq!(u64_at(data, at), 0);
        assert_eq!(u64_at(data, at + 16), 0);
        assert_eq!(data.len(), at + 24);
    }

    #[test]
    fn the_time_value_is_one_float64_tuple_of_field_data() {
        let mut f = XmlFile::new("PolyData", "", Compression::None);
        f.time_value(0.25);
        let bytes = f.finish();
        let (xml, data) = appended(&bytes);
        assert!(xml.contains("<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfComponents=\"1\" NumberOfTuples=\"1\""));
        assert_eq!(u64_at(data, 0), 8);
        assert_eq!(f64::from_le_bytes(data[8..16].try_into().unwrap()), 0.25);
    }

    #[test]
    fn a_pvd_reads_back_its_exact_times_in_time_order() {
        let mut frames = Vec::new();
        let t = [0.0, 0.1 + 0.2, 1e-7 / 3.0];
        add_frame(
            &mut frames,
            Frame {
                time: t[0],
                file: "a_0.vtu".into(),
            },
        );
        add_frame(
            &mut frames,
            Frame {
                time: t[1],
                file: "a_2.vtu".into(),
            },
        );
        add_frame(
            &mut frames,
            Frame {
                time: t[2],
                file: "a_1.vtu".into(),
            },
        );
        // A frame written again (a resumed run) replaces the old one.
        add_frame(
            &mut frames,
            Frame {
                time: t[1] + 1e-6,
                file: "a_2.vtu".into(),
            },
        );
        let dir = std::env::temp_dir().join(format!("silodem-pvd-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.pvd");
        write_pvd(&path, &frames).unwrap();
        let back = read_pvd(&path).unwrap();
        assert_eq!(back, frames);
        let files: Vec<&str> = back.iter().map(|f| f.file.as_str()).collect();
        assert_eq!(files, ["a_0.vtu", "a_1.vtu", "a_2.vtu"]);
        assert_eq!(back[1].time.to_bits(), t[2].to_bits());
        assert_eq!(back[2].time.to_bits(), (t[1] + 1e-6).to_bits());
        assert_eq!(read_pvd(&dir.join("none.pvd")).unwrap(), vec![]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
