#include "lab/export/recording_export.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <variant>
#include <vector>

#include "common/edge/record/proto_schema.hpp"
#include "common/edge/record/record_codec.hpp"
#include "common/edge/record/recording_reader.hpp"
#include "ffteleop/version.hpp"
#include "idl/recording.pb.h"
#include "lab/analysis/metrics_json.hpp"
#include "lab/export/mcap_writer.hpp"

namespace ffteleop {

namespace fs = std::filesystem;
namespace pb = google::protobuf;

namespace {

// A recording's streams, numbered as the fields of record::Record's oneof.
enum Stream : int {
  kHeader = 1,
  kCommandSent = 2,
  kCommandReceived = 3,
  kStateSent = 4,
  kStateReceived = 5,
  kSlaveStep = 6,
  kEvent = 7,
};
constexpr int kStreamCount = 8;  // index by Stream; 0 unused

std::string_view stream_name(int stream) {
  static constexpr std::array<std::string_view, kStreamCount> kNames = {
      "",           "header",         "command_sent", "command_received",
      "state_sent", "state_received", "slave_step",   "event"};
  return kNames[static_cast<std::size_t>(stream)];
}

// RecordBody's alternatives are in the order of the oneof's fields 2..7.
int stream_of(const RecordBody& body) { return static_cast<int>(body.index()) + kCommandSent; }

const pb::FieldDescriptor& record_field(int stream) {
  return *record::Record::descriptor()->FindFieldByNumber(stream);
}
const pb::Descriptor& stream_descriptor(int stream) { return *record_field(stream).message_type(); }

// The streams a role writes by design (their channels exist even when empty).
std::vector<int> expected_streams(const std::string& role) {
  if (role == "master") return {kCommandSent, kStateReceived, kEvent};
  if (role == "slave") return {kCommandReceived, kStateSent, kSlaveStep, kEvent};
  return {kEvent};
}

std::string sanitized(std::string text) {
  for (char& ch : text) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '_' && ch != '-') {
      ch = '_';
    }
  }
  return text.empty() ? "unknown" : text;
}

struct Source {
  std::string path;
  std::unique_ptr<RecordingReader> reader;
  std::string name;  // "master", "slave", "slave-run2"
  // The next record, read ahead for the merge by log time.
  std::optional<RecordBody> pending;
  std::int64_t pending_log_ns = 0;
  std::int64_t pending_publish_ns = 0;
  const char* pending_log_field = "";
  std::uint64_t pending_end = 0;     // byte offset just past it
  std::uint64_t pending_number = 0;  // 1 = the first record after the header
  bool last_was_stop = false;
};

// Opens every recording (throws for a missing file or one that is not a
// recording) and names each (see recording_export.hpp).
std::vector<Source> open_sources(const std::vector<std::string>& paths) {
  if (paths.empty()) throw std::runtime_error("no recordings given");
  std::vector<Source> sources;
  for (const std::string& path : paths) {
    Source s;
    s.path = path;
    s.reader = std::make_unique<RecordingReader>(path);
    sources.push_back(std::move(s));
  }
  std::map<std::string, std::vector<Source*>> by_role;
  for (Source& s : sources) by_role[sanitized(s.reader->header().role)].push_back(&s);
  // Not a structured binding: clang 14 cannot capture one in the lambda below.
  for (auto& entry : by_role) {
    const std::string& role = entry.first;
    std::vector<Source*>& group = entry.second;
    if (group.size() == 1) {
      group.front()->name = role;
      continue;
    }
    const auto unique_by = [&](auto key) {
      std::set<std::string> seen;
      for (const Source* s : group) {
        if (!seen.insert(sanitized(key(*s))).second) return false;
      }
      return true;
    };
    const auto stem = [](const Source& s) { return fs::path(s.path).stem().string(); };
    const auto folder = [](const Source& s) {
      return fs::absolute(fs::path(s.path)).parent_path().filename().string();
    };
    if (unique_by(stem)) {
      for (Source* s : group) s->name = role + "-" + sanitized(stem(*s));
    } else if (unique_by(folder)) {
      for (Source* s : group) s->name = role + "-" + sanitized(folder(*s));
    } else {
      for (std::size_t i = 0; i < group.size(); ++i) {
        group[i]->name = role + "-" + std::to_string(i + 1);
      }
    }
  }
  return sources;
}

// The record's log time (a stamp of the recording host's own clock: when it
// took, sent or did it) and publish time (the sample's stamp_ns, from the
// sender's clock), in ns; the field the log time comes from.
struct Stamps {
  std::int64_t log_ns;
  std::int64_t publish_ns;
  const char* log_field;
};
Stamps stamps_of(const RecordBody& body) {
  struct Visitor {
    Stamps operator()(const SentCommandEntry& e) const {
      return {e.send_stamp_ns, e.command.stamp_ns, "send_stamp_ns"};
    }
    Stamps operator()(const ReceivedCommandEntry& e) const {
      return {e.reception_stamp_ns, e.command.stamp_ns, "reception_stamp_ns"};
    }
    Stamps operator()(const SentStateEntry& e) const {
      return {e.state.stamp_ns, e.state.stamp_ns, "state.stamp_ns"};
    }
    Stamps operator()(const ReceivedStateEntry& e) const {
      return {e.reception_stamp_ns, e.state.stamp_ns, "reception_stamp_ns"};
    }
    Stamps operator()(const SlaveStepEntry& e) const {
      return {e.stamp_ns, e.stamp_ns, "stamp_ns"};
    }
    Stamps operator()(const EventEntry& e) const { return {e.stamp_ns, e.stamp_ns, "stamp_ns"}; }
  };
  return std::visit(Visitor{}, body);
}

std::string reading_warning(const Source& s) {
  const RecordingReader& r = *s.reader;
  switch (r.stop_reason()) {
    case ReadStop::kTruncated:
    case ReadStop::kCorrupt:
    case ReadStop::kIoError:
      return s.path + ": " + std::string(read_stop_name(r.stop_reason())) + " at byte " +
             std::to_string(r.stop_offset()) + " (" + r.stop_detail() + "): exported the " +
             std::to_string(r.records_read()) + " records before it (the header included)";
    default:
      break;
  }
  if (!s.last_was_stop) {
    return s.path +
           ": does not end with the writer's STOP event: its process did not close it (every "
           "record in the file was exported)";
  }
  return {};
}

// Reads the source's next record into `pending` (nothing at its end).
void advance(Source& s) {
  s.pending = s.reader->next();
  if (!s.pending) return;
  const Stamps st = stamps_of(*s.pending);
  s.pending_log_ns = st.log_ns;
  s.pending_publish_ns = st.publish_ns;
  s.pending_log_field = st.log_field;
  s.pending_end = s.reader->offset();
  ++s.pending_number;
  if (const auto* e = std::get_if<EventEntry>(&*s.pending)) {
    s.last_was_stop = e->kind == EventKind::kStop;
  } else {
    s.last_was_stop = false;
  }
}

// Calls emit(source, body) for every record of every source, in log time
// order across sources (ties: the earlier source), each source's records in
// file order (a source's head waits while another's is earlier).
template <typename Emit>
void merge_records(std::vector<Source>& sources, Emit&& emit) {
  for (Source& s : sources) advance(s);
  for (;;) {
    Source* next = nullptr;
    for (Source& s : sources) {
      if (s.pending && (next == nullptr || s.pending_log_ns < next->pending_log_ns)) next = &s;
    }
    if (next == nullptr) break;
    emit(*next, *next->pending);
    advance(*next);
  }
}

// Every record of one source in file order.
template <typename Emit>
void file_records(Source& s, Emit&& emit) {
  for (advance(s); s.pending; advance(s)) emit(s, *s.pending);
}

// The body of a record as its recording.proto message (idl/recording.proto).
const pb::Message& body_message(const RecordBody& body, record::Record& scratch) {
  record_codec::to_proto(body, scratch);
  return scratch.GetReflection()->GetMessage(scratch, &record_field(stream_of(body)));
}

std::string json_array(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += ",";
    out += json_string(items[i]);
  }
  return out + "]";
}

// ------------------------------------------------------------------- MCAP

class McapExport {
 public:
  McapExport(const std::string& path, std::vector<Source>& sources)
      : writer_(path, {.profile = "", .library = std::string("ffteleop ") + kVersion}),
        sources_(sources),
        channels_(sources.size()) {}

  ExportSummary run() {
    for (std::size_t i = 0; i < sources_.size(); ++i) start_source(i);
    merge_records(sources_, [&](Source& s, const RecordBody& body) { write(s, body); });
    ExportSummary summary;
    for (const Source& s : sources_) {
      if (std::string w = reading_warning(s); !w.empty()) summary.warnings.push_back(std::move(w));
    }
    writer_.close();
    summary.output = writer_.path();
    summary.bytes = writer_.bytes_written();
    for (const auto& [id, topic] : topics_)
      summary.channels.push_back({topic, writer_.message_count(id)});
    return summary;
  }

 private:
  std::size_t index_of(const Source& s) const {
    return static_cast<std::size_t>(&s - sources_.data());
  }

  std::uint16_t schema(int stream) {
    std::uint16_t& id = schemas_[static_cast<std::size_t>(stream)];
    if (id == 0) {
      const pb::Descriptor& d = stream_descriptor(stream);
      id = writer_.add_schema(d.full_name(), "protobuf", file_descriptor_set(d));
    }
    return id;
  }

  std::uint16_t channel(std::size_t source, int stream) {
    std::optional<std::uint16_t>& id = channels_[source][static_cast<std::size_t>(stream)];
    if (!id) {
      const Source& s = sources_[source];
      const std::string topic = "/" + s.name + "/" + std::string(stream_name(stream));
      id = writer_.add_channel(schema(stream), topic, "protobuf",
                               {{"recording", s.path}, {"role", s.reader->header().role}});
      topics_.emplace_back(*id, topic);
    }
    return *id;
  }

  // The header: a Metadata record "ffteleop.<name>.header" and one message on
  // /<name>/header at the process's start stamp.
  void start_source(std::size_t i) {
    Source& s = sources_[i];
    const RecordingHeader& h = s.reader->header();
    writer_.add_metadata("ffteleop." + s.name + ".header",
                         {{"recording", s.path},
                          {"role", h.role},
                          {"controller", h.controller},
                          {"scenario_text", h.scenario_text},
                          {"ffteleop_version", h.ffteleop_version},
                          {"host", h.host},
                          {"pid", std::to_string(h.pid)},
                          {"start_realtime_ns", std::to_string(h.start_realtime_ns)},
                          {"loop_period_ns", std::to_string(h.loop_period_ns)},
                          {"command_line", h.command_line},
                          {"argv", json_array(h.argv)},
                          {"diagnostic_names", json_array(h.diagnostic_names)},
                          {"diagnostic_units", json_array(h.diagnostic_units)},
                          {"format_version", std::to_string(h.format_version)}});
    const std::uint16_t id = channel(i, kHeader);
    for (const int stream : expected_streams(h.role)) channel(i, stream);
    if (h.start_realtime_ns <= 0) {
      throw std::runtime_error(s.path + ": header start_realtime_ns " +
                               std::to_string(h.start_realtime_ns) +
                               " is not a positive CLOCK_REALTIME stamp (MCAP log times are "
                               "unsigned ns since 1970)");
    }
    record::Header header;
    record_codec::to_proto(h, header);
    const auto t = static_cast<std::uint64_t>(h.start_realtime_ns);
    writer_.write_message(id, t, t, header.SerializeAsString());
  }

  void write(Source& s, const RecordBody& body) {
    const int stream = stream_of(body);
    if (s.pending_log_ns <= 0) {
      throw std::runtime_error(
          s.path + ": record " + std::to_string(s.pending_number) + " (" +
          std::string(stream_name(stream)) + ", ending at byte " + std::to_string(s.pending_end) +
          "): " + s.pending_log_field + " " + std::to_string(s.pending_log_ns) +
          " is not a positive CLOCK_REALTIME stamp (MCAP log times are unsigned ns since 1970)");
    }
    const auto log = static_cast<std::uint64_t>(s.pending_log_ns);
    // A sample's own stamp comes from the sender (and a rejected sample's may
    // be anything): MCAP's rule for an unknown publish time is the log time.
    const std::uint64_t publish =
        s.pending_publish_ns > 0 ? static_cast<std::uint64_t>(s.pending_publish_ns) : log;
    body_message(body, scratch_).SerializeToString(&data_);
    writer_.write_message(channel(index_of(s), stream), log, publish, data_);
  }

  mcap::Writer writer_;
  std::vector<Source>& sources_;
  std::vector<std::array<std::optional<std::uint16_t>, kStreamCount>> channels_;
  std::array<std::uint16_t, kStreamCount> schemas_{};
  std::vector<std::pair<std::uint16_t, std::string>> topics_;
  record::Record scratch_;
  std::string data_;
};

// -------------------------------------------------------------------- CSV

// A file written as PATH.tmp, renamed by commit(), removed if never committed.
class TmpFile {
 public:
  explicit TmpFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp") {
    file_ = std::fopen(tmp_.c_str(), "wb");
    if (file_ == nullptr) {
      throw std::runtime_error(tmp_ + ": cannot create: " + std::strerror(errno));
    }
  }
  ~TmpFile() {
    if (file_ != nullptr) std::fclose(file_);
    if (!committed_) std::remove(tmp_.c_str());
  }
  TmpFile(const TmpFile&) = delete;
  TmpFile& operator=(const TmpFile&) = delete;

  void write(std::string_view text) {
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
      throw std::runtime_error(tmp_ + ": write failed: " + std::strerror(errno));
    }
  }
  void close() {
    std::FILE* f = file_;
    file_ = nullptr;
    if (std::fflush(f) != 0 || std::ferror(f) != 0) {
      const int error = errno;
      std::fclose(f);
      throw std::runtime_error(tmp_ + ": write failed: " + std::strerror(error));
    }
    if (std::fclose(f) != 0) {
      throw std::runtime_error(tmp_ + ": close failed: " + std::strerror(errno));
    }
  }
  void commit() {
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      throw std::runtime_error(path_ + ": cannot rename " + tmp_ +
                               " to it: " + std::strerror(errno));
    }
    committed_ = true;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string tmp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

void append_csv_cell(std::string& row, std::string_view text) {
  if (text.find_first_of(",\"\n\r") == std::string_view::npos) {
    row += text;
    return;
  }
  row += '"';
  for (const char ch : text) {
    if (ch == '"') row += '"';
    row += ch;
  }
  row += '"';
}

template <typename T>
void append_number(std::string& row, T value) {
  char buf[64];
  // Shortest text that reads back as the same value (doubles included).
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  row.append(buf, ec == std::errc() ? end : buf);
}

// One scalar of a message: a path of fields from the stream's message, and
// for a repeated field the element.
struct Column {
  std::vector<const pb::FieldDescriptor*> path;
  int element = -1;
  std::string name;
};

void add_columns(const pb::Descriptor& d, std::vector<const pb::FieldDescriptor*>& path,
                 const std::string& prefix, const std::vector<std::string>& element_names,
                 std::vector<Column>& out) {
  for (int i = 0; i < d.field_count(); ++i) {
    const pb::FieldDescriptor* f = d.field(i);
    // Older recordings' fixed diagnostics are read into diagnostic_values.
    if (d.full_name() == "ffteleop.record.SlaveStep" && f->name() == "diagnostics") continue;
    path.push_back(f);
    const std::string name = prefix + std::string(f->name());
    if (f->is_repeated()) {
      if (f->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE) {
        for (std::size_t k = 0; k < element_names.size(); ++k) {
          out.push_back({path, static_cast<int>(k), name + "." + element_names[k]});
        }
      }
    } else if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      add_columns(*f->message_type(), path, name + ".", element_names, out);
    } else {
      out.push_back({path, -1, name});
    }
    path.pop_back();
  }
}

void append_value(std::string& row, const pb::Message& root, const Column& c) {
  const pb::Message* m = &root;
  for (std::size_t i = 0; i + 1 < c.path.size(); ++i) {
    m = &m->GetReflection()->GetMessage(*m, c.path[i]);
  }
  const pb::FieldDescriptor* f = c.path.back();
  const pb::Reflection& r = *m->GetReflection();
  if (c.element >= 0 && c.element >= r.FieldSize(*m, f)) return;  // an empty cell
  const bool rep = c.element >= 0;
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_INT32:
      append_number(row, rep ? r.GetRepeatedInt32(*m, f, c.element) : r.GetInt32(*m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_INT64:
      append_number(row, rep ? r.GetRepeatedInt64(*m, f, c.element) : r.GetInt64(*m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_UINT32:
      append_number(row, rep ? r.GetRepeatedUInt32(*m, f, c.element) : r.GetUInt32(*m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_UINT64:
      append_number(row, rep ? r.GetRepeatedUInt64(*m, f, c.element) : r.GetUInt64(*m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
      append_number(row, rep ? r.GetRepeatedDouble(*m, f, c.element) : r.GetDouble(*m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_FLOAT:
      append_number(row, rep ? r.GetRepeatedFloat(*m, f, c.element) : r.GetFloat(*m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_BOOL:
      row += (rep ? r.GetRepeatedBool(*m, f, c.element) : r.GetBool(*m, f)) ? "true" : "false";
      break;
    case pb::FieldDescriptor::CPPTYPE_ENUM: {
      const int v = rep ? r.GetRepeatedEnumValue(*m, f, c.element) : r.GetEnumValue(*m, f);
      const pb::EnumValueDescriptor* e = f->enum_type()->FindValueByNumber(v);
      if (e != nullptr) {
        row += e->name();
      } else {
        append_number(row, v);  // a number this build has no name for
      }
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_STRING:
      append_csv_cell(row, rep ? r.GetRepeatedString(*m, f, c.element) : r.GetString(*m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      break;
  }
}

// One stream of one recording: <dir>/<name>_<stream>.csv, opened at its first
// row (a slave step's diagnostic columns are known then) or at the end.
class CsvStream {
 public:
  CsvStream(std::string path, int stream, const RecordingHeader& header)
      : path_(std::move(path)), stream_(stream), header_(header) {}

  void row(std::int64_t log_ns, const RecordBody& body, record::Record& scratch) {
    if (!file_) open(&body);
    line_.clear();
    append_number(line_, log_ns);
    const pb::Message& m = body_message(body, scratch);
    for (const Column& c : columns_) {
      line_ += ',';
      append_value(line_, m, c);
    }
    line_ += '\n';
    file_->write(line_);
    ++rows_;
  }
  void close() {
    if (!file_) open(nullptr);
    file_->close();
  }
  void commit() { file_->commit(); }
  const std::string& path() const { return path_; }
  std::uint64_t rows() const { return rows_; }

 private:
  void open(const RecordBody* first) {
    std::vector<std::string> element_names;  // of SlaveStep.diagnostic_values
    if (stream_ == kSlaveStep) {
      element_names = header_.diagnostic_names;
      const auto* step = first ? std::get_if<SlaveStepEntry>(first) : nullptr;
      if (element_names.empty() && step != nullptr) {
        if (step->diagnostics.legacy) {
          element_names.assign(kLegacyDiagnosticNames.begin(), kLegacyDiagnosticNames.end());
        } else {
          for (std::size_t k = 0; k < step->diagnostics.count; ++k) {
            element_names.push_back(std::to_string(k));
          }
        }
      }
    }
    std::vector<const pb::FieldDescriptor*> path;
    add_columns(stream_descriptor(stream_), path, "", element_names, columns_);
    file_ = std::make_unique<TmpFile>(path_);
    std::string head = "log_time_ns";
    for (const Column& c : columns_) {
      head += ',';
      append_csv_cell(head, c.name);
    }
    head += '\n';
    file_->write(head);
  }

  std::string path_;
  int stream_;
  const RecordingHeader& header_;
  std::vector<Column> columns_;
  std::unique_ptr<TmpFile> file_;
  std::string line_;
  std::uint64_t rows_ = 0;
};

// <dir>/<name>_header.csv: field,value; one row per field (repeated fields one
// row per element, "argv.0", "argv.1", ...).
std::unique_ptr<TmpFile> write_header_csv(const std::string& path, const RecordingHeader& h,
                                          std::uint64_t& rows) {
  record::Header header;
  record_codec::to_proto(h, header);
  auto file = std::make_unique<TmpFile>(path);
  std::string text = "field,value\n";
  rows = 0;
  const pb::Descriptor& d = *header.GetDescriptor();
  for (int i = 0; i < d.field_count(); ++i) {
    const pb::FieldDescriptor* f = d.field(i);
    const int n = f->is_repeated() ? header.GetReflection()->FieldSize(header, f) : 1;
    for (int k = 0; k < n; ++k) {
      std::string name(f->name());
      if (f->is_repeated()) name += "." + std::to_string(k);
      append_csv_cell(text, name);
      text += ',';
      append_value(text, header, {{f}, f->is_repeated() ? k : -1, name});
      text += '\n';
      ++rows;
    }
  }
  file->write(text);
  file->close();
  return file;
}

}  // namespace

ExportSummary export_mcap(const std::vector<std::string>& recordings,
                          const std::string& mcap_path) {
  std::vector<Source> sources = open_sources(recordings);
  // The rename at the end would replace a recording given as the output.
  for (const Source& s : sources) {
    std::error_code ec;
    if (fs::equivalent(s.path, mcap_path, ec)) {
      throw std::runtime_error(mcap_path + ": is one of the recordings being exported");
    }
  }
  return McapExport(mcap_path, sources).run();
}

ExportSummary export_csv(const std::vector<std::string>& recordings, const std::string& dir) {
  std::vector<Source> sources = open_sources(recordings);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the folder: " + ec.message());

  ExportSummary summary;
  summary.output = dir;
  std::vector<std::unique_ptr<TmpFile>> headers;
  std::vector<std::unique_ptr<CsvStream>> all;
  record::Record scratch;
  for (Source& s : sources) {
    const RecordingHeader& h = s.reader->header();
    const std::string base = (fs::path(dir) / s.name).string() + "_";
    std::uint64_t header_rows = 0;
    headers.push_back(write_header_csv(base + "header.csv", h, header_rows));
    summary.channels.push_back({headers.back()->path(), header_rows});

    std::array<CsvStream*, kStreamCount> streams{};
    const auto stream_file = [&](int stream) {
      if (streams[static_cast<std::size_t>(stream)] == nullptr) {
        all.push_back(std::make_unique<CsvStream>(base + std::string(stream_name(stream)) + ".csv",
                                                  stream, h));
        streams[static_cast<std::size_t>(stream)] = all.back().get();
      }
      return streams[static_cast<std::size_t>(stream)];
    };
    for (const int stream : expected_streams(h.role)) stream_file(stream);
    file_records(s, [&](Source& src, const RecordBody& body) {
      stream_file(stream_of(body))->row(src.pending_log_ns, body, scratch);
    });
    if (std::string w = reading_warning(s); !w.empty()) summary.warnings.push_back(std::move(w));
  }
  for (auto& stream : all) stream->close();
  for (auto& file : headers) file->commit();
  for (auto& stream : all) {
    stream->commit();
    summary.channels.push_back({stream->path(), stream->rows()});
  }
  return summary;
}

}  // namespace ffteleop
