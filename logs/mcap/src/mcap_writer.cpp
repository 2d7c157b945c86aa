#include "mpcde/logs/mcap_writer.hpp"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <stdexcept>
#include <tuple>

namespace mpcde::logs::mcap {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr std::size_t kMagicSize = 8;

// Opcodes of the records written here (the specification's "Records" section).
enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Little-endian fields, as the specification's "Serialization" section has them.
class Bytes {
 public:
  Bytes& u8(uint8_t v) { return raw(&v, 1); }
  Bytes& u16(uint16_t v) { return little(v, 2); }
  Bytes& u32(uint32_t v) { return little(v, 4); }
  Bytes& u64(uint64_t v) { return little(v, 8); }
  Bytes& text(const std::string& s) { return u32(uint32_t(s.size())).raw(s.data(), s.size()); }
  Bytes& raw(const void* p, std::size_t n) {
    data_.append(static_cast<const char*>(p), n);
    return *this;
  }
  Bytes& raw(const std::string& s) { return raw(s.data(), s.size()); }
  // A uint32 byte length, then the bytes (Array, Map, and a Schema's data).
  Bytes& sized(const std::string& s) { return text(s); }
  const std::string& str() const { return data_; }

 private:
  Bytes& little(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) data_.push_back(char((v >> (8 * i)) & 0xff));
    return *this;
  }
  std::string data_;
};

std::string record(uint8_t op, const std::string& content) {
  return Bytes().u8(op).u64(content.size()).raw(content).str();
}

uint32_t crc32_of(const std::string& bytes, uint32_t crc = 0) {
  return uint32_t(::crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), uInt(bytes.size())));
}

const char* compression_name(Compression c) {
  switch (c) {
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
    case Compression::kNone: return "";
  }
  return "";
}

std::string compress(Compression c, const std::string& in) {
  std::string out;
  if (c == Compression::kZstd) {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
  } else if (c == Compression::kLz4) {  // the LZ4 frame format, as the specification asks
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
    out.resize(n);
  } else {
    out = in;
  }
  return out;
}

}  // namespace

Writer::Writer(const std::string& path, WriterOptions options)
    : out_(path, std::ios::binary | std::ios::trunc), path_(path), options_(std::move(options)) {
  if (!out_) throw std::runtime_error("cannot write " + path);
  emit(std::string(kMagic, kMagicSize));
  emit(record(kHeader, Bytes().text(options_.profile).text(options_.library).str()));
}

Writer::~Writer() {
  if (closed_) return;
  try {
    close();
  } catch (const std::exception&) {
    // A destructor cannot report it; close() does.
  }
}

void Writer::emit(const std::string& bytes) {
  out_.write(bytes.data(), std::streamsize(bytes.size()));
  position_ += bytes.size();
  data_crc_ = crc32_of(bytes, data_crc_);
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (schema_records_.size() >= 0xffff) throw std::runtime_error("more than 65535 schemas");
  const uint16_t id = uint16_t(schema_records_.size() + 1);
  schema_records_.push_back(record(kSchema, Bytes().u16(id).text(name).text(encoding).sized(data).str()));
  chunk_ += schema_records_.back();
  return id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                             const std::map<std::string, std::string>& metadata) {
  if (schema_id > schema_records_.size()) throw std::runtime_error("channel '" + topic + "': no schema " + std::to_string(schema_id));
  if (channel_records_.size() >= 0xffff) throw std::runtime_error("more than 65535 channels");
  const uint16_t id = uint16_t(channel_records_.size() + 1);
  Bytes entries;
  for (const auto& [key, value] : metadata) entries.text(key).text(value);
  channel_records_.push_back(record(
      kChannel, Bytes().u16(id).u16(schema_id).text(topic).text(message_encoding).sized(entries.str()).str()));
  chunk_ += channel_records_.back();
  sequence_.push_back(0);
  return id;
}

void Writer::write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns, const std::string& data) {
  if (channel_id == 0 || channel_id > sequence_.size()) throw std::runtime_error("no channel " + std::to_string(channel_id));
  const uint32_t sequence = sequence_[channel_id - 1]++;
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  chunk_ += record(kMessage, Bytes().u16(channel_id).u32(sequence).u64(log_time_ns).u64(publish_time_ns).raw(data).str());
  chunk_start_ = chunk_has_messages_ ? std::min(chunk_start_, log_time_ns) : log_time_ns;
  chunk_end_ = chunk_has_messages_ ? std::max(chunk_end_, log_time_ns) : log_time_ns;
  first_time_ = message_count_ ? std::min(first_time_, log_time_ns) : log_time_ns;
  last_time_ = message_count_ ? std::max(last_time_, log_time_ns) : log_time_ns;
  chunk_has_messages_ = true;
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= options_.chunk_size) flush_chunk();
}

void Writer::flush_chunk() {
  if (chunk_.empty()) return;
  const std::string compressed = compress(options_.compression, chunk_);
  ChunkIndex index{};
  index.start_time = chunk_has_messages_ ? chunk_start_ : 0;
  index.end_time = chunk_has_messages_ ? chunk_end_ : 0;
  index.offset = position_;
  index.compressed_size = compressed.size();
  index.uncompressed_size = chunk_.size();
  const std::string chunk = record(kChunk, Bytes()
                                               .u64(index.start_time)
                                               .u64(index.end_time)
                                               .u64(chunk_.size())
                                               .u32(crc32_of(chunk_))
                                               .text(compression_name(options_.compression))
                                               .u64(compressed.size())
                                               .raw(compressed)
                                               .str());
  index.length = chunk.size();
  emit(chunk);
  const uint64_t indexes_start = position_;
  for (const auto& [channel, entries] : chunk_index_) {  // by channel id
    Bytes array;
    for (const auto& [time, offset] : entries) array.u64(time).u64(offset);
    index.message_index_offsets.emplace_back(channel, position_);
    emit(record(kMessageIndex, Bytes().u16(channel).sized(array.str()).str()));
  }
  index.message_index_length = position_ - indexes_start;
  chunks_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void Writer::close() {
  if (closed_) return;
  closed_ = true;
  flush_chunk();
  emit(record(kDataEnd, Bytes().u32(data_crc_).str()));

  // The summary, in groups of one opcode each, and where each group starts.
  const uint64_t summary_start = position_;
  std::string summary;
  std::vector<std::tuple<uint8_t, uint64_t, uint64_t>> groups;
  auto group = [&](uint8_t op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const uint64_t start = summary_start + summary.size();
    for (const std::string& r : records) summary += r;
    groups.emplace_back(op, start, summary_start + summary.size() - start);
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  Bytes counts;
  for (const auto& [channel, count] : channel_counts_) counts.u16(channel).u64(count);
  group(kStatistics, {record(kStatistics, Bytes()
                                              .u64(message_count_)
                                              .u16(uint16_t(schema_records_.size()))
                                              .u32(uint32_t(channel_records_.size()))
                                              .u32(0)  // attachments
                                              .u32(0)  // metadata
                                              .u32(uint32_t(chunks_.size()))
                                              .u64(message_count_ ? first_time_ : 0)
                                              .u64(message_count_ ? last_time_ : 0)
                                              .sized(counts.str())
                                              .str())});
  std::vector<std::string> chunk_indexes;
  for (const ChunkIndex& c : chunks_) {
    Bytes offsets;
    for (const auto& [channel, offset] : c.message_index_offsets) offsets.u16(channel).u64(offset);
    chunk_indexes.push_back(record(kChunkIndex, Bytes()
                                                    .u64(c.start_time)
                                                    .u64(c.end_time)
                                                    .u64(c.offset)
                                                    .u64(c.length)
                                                    .sized(offsets.str())
                                                    .u64(c.message_index_length)
                                                    .text(compression_name(options_.compression))
                                                    .u64(c.compressed_size)
                                                    .u64(c.uncompressed_size)
                                                    .str()));
  }
  group(kChunkIndex, chunk_indexes);
  const uint64_t offsets_start = summary_start + summary.size();
  for (const auto& [op, start, length] : groups) {
    summary += record(kSummaryOffset, Bytes().u8(op).u64(start).u64(length).str());
  }
  // The footer's CRC covers the summary through the footer's summary_offset_start field.
  const std::string footer_head = Bytes().u8(kFooter).u64(8 + 8 + 4).u64(summary_start).u64(offsets_start).str();
  const uint32_t summary_crc = crc32_of(summary + footer_head);
  emit(summary);
  emit(footer_head + Bytes().u32(summary_crc).str());
  emit(std::string(kMagic, kMagicSize));
  out_.flush();
  if (!out_) throw std::runtime_error("write error on " + path_);
  out_.close();
}

}  // namespace mpcde::logs::mcap
