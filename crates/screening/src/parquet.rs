//! Shards as Parquet files (cargo feature `parquet`): one row per
//! assembly, with the columns another tool groups and filters on, and the
//! whole record as JSON for `screen merge`.
//!
//! | column | Parquet type | what |
//! |---|---|---|
//! | `index` | INT64 | enumeration index |
//! | `id` | BYTE_ARRAY (UTF8) | assembly id |
//! | `verdict` | BYTE_ARRAY (UTF8) | `accept` or `reject`, before duplicates: those need every shard, so the merge marks them |
//! | `stage` | BYTE_ARRAY (UTF8) | `coarse` or `full` |
//! | `mass_kg` | DOUBLE | total mass |
//! | `class_key` | FIXED_LEN_BYTE_ARRAY | the DH class key ([`crate::class_key`]): equal keys, equal kinematics |
//! | `record` | BYTE_ARRAY (UTF8) | the [`AssemblyResult`] as JSON |
//!
//! The file's key-value metadata `mrr.shard` holds the shard's
//! [`Header`] as JSON. Every row group holds [`ROW_GROUP`] rows at most.

use crate::shard::{Header, ShardFile};
use crate::{AssemblyResult, Stage, Verdict, class_key};
use parquet::basic::Compression;
use parquet::data_type::{
    ByteArray, ByteArrayType, DoubleType, FixedLenByteArray, FixedLenByteArrayType, Int64Type,
};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{ChunkReader, FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::RowAccessor;
use parquet::schema::parser::parse_message_type;
use std::io::Write;
use std::sync::Arc;

/// Rows per row group.
pub const ROW_GROUP: usize = 4096;

/// The metadata key of the shard header.
pub const HEADER_KEY: &str = "mrr.shard";

/// Why a Parquet shard could not be written or read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The Parquet library failed (I/O, a file that is not Parquet).
    #[error("{name}: {source}")]
    Parquet {
        /// The file, or `a shard` when writing.
        name: String,
        /// Why.
        source: parquet::errors::ParquetError,
    },
    /// A JSON record or header did not encode or decode.
    #[error("{what}: {why}")]
    Json {
        /// Which: `the shard header`, `row 12's record`.
        what: String,
        /// Why.
        why: String,
    },
    /// The file is Parquet but not an mrr shard.
    #[error("{0}")]
    NotAShard(String),
    /// Records whose class keys differ in width: another layout's rows.
    #[error("row {row}: a class key of {found} bytes, the others have {expected}")]
    KeyWidth {
        /// Row, from 1.
        row: usize,
        /// Its width.
        found: usize,
        /// The first row's.
        expected: usize,
    },
}

/// The verdict a shard row carries: `judge` alone, with no duplicates.
fn shard_verdict(r: &AssemblyResult) -> &'static str {
    match crate::shard_verdict(r) {
        Verdict::Reject => "reject",
        _ => "accept",
    }
}

fn stage(r: &AssemblyResult) -> &'static str {
    match r.stage {
        Stage::Full => "full",
        Stage::Coarse => "coarse",
    }
}

/// Write one shard: `header`, then `results` (unclassified, index order).
pub fn write<W: Write + Send>(
    out: W,
    header: &Header,
    results: &[AssemblyResult],
) -> Result<(), Error> {
    write_rows(out, header, results).map_err(|e| match e {
        Failed::Parquet(source) => Error::Parquet {
            name: format!("shard {}", header.shard),
            source,
        },
        Failed::Other(e) => e,
    })
}

/// A failure inside [`write_rows`] or [`read_rows`], before the file is
/// named.
enum Failed {
    Parquet(parquet::errors::ParquetError),
    Other(Error),
}

impl From<parquet::errors::ParquetError> for Failed {
    fn from(e: parquet::errors::ParquetError) -> Self {
        Failed::Parquet(e)
    }
}

impl From<Error> for Failed {
    fn from(e: Error) -> Self {
        Failed::Other(e)
    }
}

fn write_rows<W: Write + Send>(
    out: W,
    header: &Header,
    results: &[AssemblyResult],
) -> Result<(), Failed> {
    let keys: Vec<String> = results.iter().map(class_key).collect();
    let width = keys.first().map_or(16, String::len);
    if let Some((row, k)) = keys.iter().enumerate().find(|(_, k)| k.len() != width) {
        return Err(Error::KeyWidth {
            row: row + 1,
            found: k.len(),
            expected: width,
        }
        .into());
    }
    let mut w = writer(out, header, width)?;
    for (g, chunk) in results.chunks(ROW_GROUP).enumerate() {
        let first = g * ROW_GROUP;
        write_group(&mut w, chunk, first, &keys[first..first + chunk.len()])?;
    }
    w.close()?;
    Ok(())
}

/// A writer of the shard schema, its class keys `width` bytes, with the
/// header in the file's metadata.
fn writer<W: Write + Send>(
    out: W,
    header: &Header,
    width: usize,
) -> Result<SerializedFileWriter<W>, Failed> {
    let schema = parse_message_type(&format!(
        "message mrr_shard {{
            REQUIRED INT64 index;
            REQUIRED BYTE_ARRAY id (UTF8);
            REQUIRED BYTE_ARRAY verdict (UTF8);
            REQUIRED BYTE_ARRAY stage (UTF8);
            REQUIRED DOUBLE mass_kg;
            REQUIRED FIXED_LEN_BYTE_ARRAY ({width}) class_key;
            REQUIRED BYTE_ARRAY record (UTF8);
        }}"
    ))?;
    let head = serde_json::to_string(header).map_err(|e| Error::Json {
        what: "the shard header".into(),
        why: e.to_string(),
    })?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_key_value_metadata(Some(vec![KeyValue::new(HEADER_KEY.to_owned(), head)]))
        .build();
    Ok(SerializedFileWriter::new(
        out,
        Arc::new(schema),
        Arc::new(props),
    )?)
}

/// One row group: the rows `chunk`, the first of them row `first` (from
/// 0), with their class keys.
fn write_group<W: Write + Send>(
    w: &mut SerializedFileWriter<W>,
    chunk: &[AssemblyResult],
    first: usize,
    keys: &[String],
) -> Result<(), Failed> {
    let text = |f: &dyn Fn(&AssemblyResult) -> String| -> Vec<ByteArray> {
        chunk
            .iter()
            .map(|r| ByteArray::from(f(r).as_str()))
            .collect()
    };
    let records = chunk
        .iter()
        .enumerate()
        .map(|(i, r)| {
            serde_json::to_string(r)
                .map(|s| ByteArray::from(s.as_str()))
                .map_err(|e| Error::Json {
                    what: format!("row {}'s record", first + i + 1),
                    why: e.to_string(),
                })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let mut rg = w.next_row_group()?;
    let mut column = 0;
    while let Some(mut c) = rg.next_column()? {
        match column {
            0 => {
                let v: Vec<i64> = chunk.iter().map(|r| r.index as i64).collect();
                c.typed::<Int64Type>().write_batch(&v, None, None)?;
            }
            1 => {
                c.typed::<ByteArrayType>()
                    .write_batch(&text(&|r| r.id.clone()), None, None)?;
            }
            2 => {
                c.typed::<ByteArrayType>().write_batch(
                    &text(&|r| shard_verdict(r).to_owned()),
                    None,
                    None,
                )?;
            }
            3 => {
                c.typed::<ByteArrayType>().write_batch(
                    &text(&|r| stage(r).to_owned()),
                    None,
                    None,
                )?;
            }
            4 => {
                let v: Vec<f64> = chunk.iter().map(|r| r.mass_kg).collect();
                c.typed::<DoubleType>().write_batch(&v, None, None)?;
            }
            5 => {
                let v: Vec<FixedLenByteArray> = keys
                    .iter()
                    .map(|k| FixedLenByteArray::from(k.as_bytes().to_vec()))
                    .collect();
                c.typed::<FixedLenByteArrayType>()
                    .write_batch(&v, None, None)?;
            }
            _ => {
                c.typed::<ByteArrayType>()
                    .write_batch(&records, None, None)?;
            }
        }
        c.close()?;
        column += 1;
    }
    rg.close()?;
    Ok(())
}

/// Read one shard written by [`write()`]; `name` is for messages.
pub fn read<R: ChunkReader + 'static>(name: &str, input: R) -> Result<ShardFile, Error> {
    let (header, rows) = open(name, input)?;
    Ok(ShardFile {
        name: name.to_owned(),
        header,
        results: rows.collect::<Result<_, _>>()?,
    })
}

/// A shard's rows, read one row group at a time.
pub type Rows = Box<dyn Iterator<Item = Result<AssemblyResult, Error>>>;

/// Open one shard written by [`write()`]: its header, and its results as
/// they are read, one row group in memory at a time.
pub fn open<R: ChunkReader + 'static>(name: &str, input: R) -> Result<(Header, Rows), Error> {
    let named = |e: Failed| match e {
        Failed::Parquet(source) => Error::Parquet {
            name: name.to_owned(),
            source,
        },
        Failed::Other(e) => e,
    };
    let (header, reader, record) = open_reader(name, input).map_err(named)?;
    let name = name.to_owned();
    let rows = parquet::record::reader::RowIter::from_file_into(Box::new(reader))
        .enumerate()
        .map(move |(i, row)| {
            let json = row
                .and_then(|row| row.get_string(record).cloned())
                .map_err(|source| Error::Parquet {
                    name: format!("{name}: row {}", i + 1),
                    source,
                })?;
            serde_json::from_str(&json).map_err(|e| Error::Json {
                what: format!("{name}: row {}'s record", i + 1),
                why: e.to_string(),
            })
        });
    Ok((header, Box::new(rows)))
}

type Opened<R> = (Header, SerializedFileReader<R>, usize);

fn open_reader<R: ChunkReader + 'static>(name: &str, input: R) -> Result<Opened<R>, Failed> {
    let reader = SerializedFileReader::new(input)?;
    let meta = reader.metadata().file_metadata();
    let head = meta
        .key_value_metadata()
        .and_then(|kv| kv.iter().find(|k| k.key == HEADER_KEY))
        .and_then(|k| k.value.clone())
        .ok_or_else(|| {
            Error::NotAShard(format!(
                "{name}: no `{HEADER_KEY}` metadata: not an mrr shard"
            ))
        })?;
    let header: Header = serde_json::from_str(&head).map_err(|e| Error::Json {
        what: format!("{name}: the shard header"),
        why: e.to_string(),
    })?;
    let record = meta
        .schema_descr()
        .columns()
        .iter()
        .position(|c| c.name() == "record")
        .ok_or_else(|| Error::NotAShard(format!("{name}: no `record` column")))?;
    Ok((header, reader, record))
}
