// An MCAP writer (https://mcap.dev/spec), written here from the format's specification: the
// magic, a header, the data section in chunks (zstd, lz4 or none) each followed by its message
// indexes, the data end with its CRC, and a summary section (schemas, channels, statistics, chunk
// indexes) with its summary offsets and the footer, so that readers can seek by time and list
// the file's topics without reading it through.
#pragma once

#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace mpcde::logs::mcap {

enum class Compression { kNone, kZstd, kLz4 };

struct WriterOptions {
  Compression compression = Compression::kZstd;
  std::size_t chunk_size = 1 << 20;  // uncompressed bytes of records a chunk collects
  std::string profile;               // "" : no well-known profile
  std::string library = "mpcde";
};

class Writer {
 public:
  // Starts the file (magic and header). Throws std::runtime_error if PATH cannot be written.
  Writer(const std::string& path, WriterOptions options = {});
  // Closes the file if close() was not called (errors then are not reported).
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // A schema or a channel: written before the first message that needs it, repeated in the
  // summary. Returns its id (from 1).
  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata = {});
  // One message; its sequence number counts the channel's messages from 0.
  void write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns, const std::string& data);
  // Writes what is left, the summary and the footer. Throws std::runtime_error on a write error.
  void close();

  uint64_t message_count() const { return message_count_; }

 private:
  struct ChunkIndex {
    uint64_t start_time, end_time, offset, length;
    std::vector<std::pair<uint16_t, uint64_t>> message_index_offsets;
    uint64_t message_index_length, compressed_size, uncompressed_size;
  };

  void emit(const std::string& bytes);  // to the file, counted and in the data CRC
  void flush_chunk();

  std::ofstream out_;
  std::string path_;
  WriterOptions options_;
  bool closed_ = false;
  uint64_t position_ = 0;
  uint32_t data_crc_ = 0;

  std::vector<std::string> schema_records_, channel_records_;  // for the summary
  std::vector<uint32_t> sequence_;                             // per channel, by id - 1
  std::map<uint16_t, uint64_t> channel_counts_;
  uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;

  std::string chunk_;  // records of the open chunk
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel: time, offset
  std::vector<ChunkIndex> chunks_;
};

}  // namespace mpcde::logs::mcap
