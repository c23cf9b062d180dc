#include "lab/sweep/shard.hpp"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "common/edge/config/scenario_io.hpp"
#include "lab/analysis/metrics_json.hpp"

namespace ffteleop {

namespace {

constexpr const char* kFormat = "ffteleop-sweep-shard 1";

std::uint64_t fnv1a(std::uint64_t hash, const std::string& text) {
  for (const char c : text) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ULL;
  }
  return hash ^ 0xff;  // separates "ab"+"c" from "a"+"bc"
}

std::string hex16(std::uint64_t hash) {
  char digest[17];
  std::snprintf(digest, sizeof digest, "%016llx", static_cast<unsigned long long>(hash));
  return digest;
}

std::optional<std::size_t> parse_count(std::string_view text) {
  std::size_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

std::string point_name(const SweepPoint& p) { return std::to_string(p.index) + " (" + p.key + ")"; }

// `ffteleop sweep FILE --shard K/N --out DIR`, to finish a shard.
std::string resume_hint(const ShardFolder& s) {
  return "complete it with `ffteleop sweep " +
         (s.manifest.file.empty() ? "FILE" : s.manifest.file) + " --shard " +
         shard_text(s.manifest.shard) + " --out " + s.dir +
         (s.manifest.mode == "live" ? " --live" : "") + "` (it resumes)";
}

}  // namespace

ShardSpec parse_shard_spec(const std::string& text) {
  const std::string what = "--shard " + text + ": ";
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) throw ConfigError(what + "expected K/N, e.g. 2/8");
  const auto k = parse_count(std::string_view(text).substr(0, slash));
  const auto n = parse_count(std::string_view(text).substr(slash + 1));
  if (!k || !n) throw ConfigError(what + "expected K/N with K and N whole numbers, e.g. 2/8");
  if (*n < 1 || *n > kMaxShards) {
    throw ConfigError(what + "N must be in [1, " + std::to_string(kMaxShards) + "]");
  }
  if (*k < 1 || *k > *n) throw ConfigError(what + "K must be in [1, N]");
  return ShardSpec{*k, *n};
}

std::string shard_text(ShardSpec shard) {
  return std::to_string(shard.k) + "/" + std::to_string(shard.n);
}

bool in_shard(std::size_t index, ShardSpec shard) { return index % shard.n == shard.k - 1; }

std::vector<const SweepPoint*> shard_points(const std::vector<SweepPoint>& points,
                                            ShardSpec shard) {
  // points[i].index == i (expand_points' order): every N-th from K - 1.
  std::vector<const SweepPoint*> mine;
  mine.reserve(points.size() / shard.n + 1);
  for (std::size_t i = shard.k - 1; i < points.size(); i += shard.n) {
    if (in_shard(points[i].index, shard)) mine.push_back(&points[i]);
  }
  return mine;
}

std::string points_digest(const std::vector<const SweepPoint*>& points) {
  std::uint64_t hash = 14695981039346656037ULL;
  for (const SweepPoint* p : points) {
    hash = fnv1a(hash, std::to_string(p->index));
    hash = fnv1a(hash, p->key);
    hash = fnv1a(hash, p->digest);
  }
  return hex16(hash);
}

std::string experiment_digest(const std::vector<SweepPoint>& points) {
  std::vector<const SweepPoint*> all;
  all.reserve(points.size());
  for (const SweepPoint& p : points) all.push_back(&p);
  return points_digest(all);
}

std::string manifest_json(const ShardManifest& m) {
  std::string out = "{\n";
  auto member = [&](const char* name, const std::string& value, bool last = false) {
    out += "  " + json_string(name) + ": " + value + (last ? "\n" : ",\n");
  };
  member("format", json_string(kFormat));
  member("experiment", json_string(m.experiment));
  member("shard", std::to_string(m.shard.k));
  member("shards", std::to_string(m.shard.n));
  member("rule", json_string("index % shards == shard - 1"));
  member("mode", json_string(m.mode));
  member("idealized", m.idealized ? "true" : "false");
  member("version", json_string(m.version));
  member("file", json_string(m.file));
  member("command", json_string(m.command));
  member("points", std::to_string(m.points));
  member("experiment_digest", json_string(m.experiment_digest));
  member("shard_points", std::to_string(m.shard_points));
  member("shard_digest", json_string(m.shard_digest), true);
  return out + "}\n";
}

ShardManifest parse_manifest(const std::string& text, const std::string& where) {
  google::protobuf::Struct root;
  const auto status = google::protobuf::util::JsonStringToMessage(text, &root);
  if (!status.ok()) {
    throw MergeError(where + ": not JSON (" + std::string(status.message()) + ")");
  }
  const auto& f = root.fields();
  auto get = [&](const char* name) -> const google::protobuf::Value& {
    const auto it = f.find(name);
    if (it == f.end()) throw MergeError(where + ": no \"" + name + "\"");
    return it->second;
  };
  auto text_of = [&](const char* name) {
    const auto& v = get(name);
    if (v.kind_case() != google::protobuf::Value::kStringValue) {
      throw MergeError(where + ": \"" + name + "\" is not a string");
    }
    return v.string_value();
  };
  auto count_of = [&](const char* name, double max) {
    const auto& v = get(name);
    if (v.kind_case() != google::protobuf::Value::kNumberValue || v.number_value() < 0 ||
        v.number_value() > max || std::floor(v.number_value()) != v.number_value()) {
      throw MergeError(where + ": \"" + name + "\" is not a count");
    }
    return static_cast<std::size_t>(v.number_value());
  };
  if (text_of("format") != kFormat) {
    throw MergeError(where + ": format \"" + text_of("format") + "\", expected \"" + kFormat +
                     "\"");
  }
  ShardManifest m;
  m.experiment = text_of("experiment");
  m.shard.k = count_of("shard", kMaxShards);
  m.shard.n = count_of("shards", kMaxShards);
  if (m.shard.n < 1 || m.shard.k < 1 || m.shard.k > m.shard.n) {
    throw MergeError(where + ": shard " + shard_text(m.shard) + " is not K/N with 1 <= K <= N");
  }
  m.mode = text_of("mode");
  const auto& idealized = get("idealized");
  if (idealized.kind_case() != google::protobuf::Value::kBoolValue) {
    throw MergeError(where + ": \"idealized\" is not true or false");
  }
  m.idealized = idealized.bool_value();
  m.version = text_of("version");
  m.file = text_of("file");
  m.command = text_of("command");
  m.points = count_of("points", 1e15);
  m.experiment_digest = text_of("experiment_digest");
  m.shard_points = count_of("shard_points", 1e15);
  m.shard_digest = text_of("shard_digest");
  return m;
}

void check_shard_set(const std::vector<ShardFolder>& shards) {
  if (shards.empty()) throw MergeError("no shard folders given");
  const ShardFolder& ref = shards.front();
  const ShardManifest& r = ref.manifest;
  for (const ShardFolder& s : shards) {
    const ShardManifest& m = s.manifest;
    const std::string than = ", but " + ref.dir + " ";
    if (m.shard.n != r.shard.n) {
      throw MergeError(s.dir + ": shard " + shard_text(m.shard) + than + "is shard " +
                       shard_text(r.shard) + " (a different number of shards)");
    }
    if (m.experiment != r.experiment) {
      throw MergeError(s.dir + ": experiment '" + m.experiment + "'" + than + "is of '" +
                       r.experiment + "'");
    }
    if (m.version != r.version) {
      throw MergeError(s.dir + ": made by ffteleop " + m.version + than + "by " + r.version +
                       " (points of different versions have different digests)");
    }
    if (m.mode != r.mode) {
      throw MergeError(s.dir + ": " + m.mode + " points" + than + "holds " + r.mode + " ones");
    }
    if (m.idealized != r.idealized) {
      throw MergeError(s.dir + (m.idealized ? ": --idealized" : ": not --idealized") + than +
                       (r.idealized ? "is" : "is not"));
    }
    if (m.points != r.points || m.experiment_digest != r.experiment_digest) {
      throw MergeError(s.dir + ": a different experiment (" + std::to_string(m.points) +
                       " points, digest " + m.experiment_digest + ")" + than + "has " +
                       std::to_string(r.points) + " points, digest " + r.experiment_digest +
                       " (another file, --passivity or scenario change)");
    }
  }
  std::map<std::size_t, const ShardFolder*> by_k;
  for (const ShardFolder& s : shards) {
    const auto [it, inserted] = by_k.emplace(s.manifest.shard.k, &s);
    if (!inserted) {
      throw MergeError(s.dir + ": shard " + shard_text(s.manifest.shard) + " again (also " +
                       it->second->dir + ")");
    }
  }
  std::vector<std::size_t> missing;
  for (std::size_t k = 1; k <= r.shard.n; ++k) {
    if (by_k.count(k) == 0) missing.push_back(k);
  }
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 10; ++i) {
      list += (i == 0 ? "" : ", ") + std::to_string(missing[i]);
    }
    if (missing.size() > 10) list += ", …";
    throw MergeError(std::string(missing.size() == 1 ? "shard " : "shards ") + list + " of " +
                     std::to_string(r.shard.n) + " missing (" + std::to_string(shards.size()) +
                     " folders given, e.g. " + ref.dir + "): run `ffteleop sweep " +
                     (r.file.empty() ? "FILE" : r.file) + " --shard " +
                     std::to_string(missing.front()) + "/" + std::to_string(r.shard.n) +
                     " --out DIR` and give DIR too");
  }
}

void check_shard_rows(const ShardFolder& shard, const std::vector<SweepPoint>& points,
                      const std::vector<StoredRowId>& rows) {
  const ShardSpec spec = shard.manifest.shard;
  const std::vector<const SweepPoint*> mine = shard_points(points, spec);
  if (shard.manifest.shard_points != mine.size() ||
      shard.manifest.shard_digest != points_digest(mine)) {
    throw MergeError(shard.dir + ": shard.json describes " +
                     std::to_string(shard.manifest.shard_points) +
                     " points that are not the experiment's share " + shard_text(spec) + " (" +
                     std::to_string(mine.size()) + " points)");
  }
  std::set<std::size_t> seen;
  for (const StoredRowId& row : rows) {
    // A row's index names its point; the key must be that point's (a search
    // over all keys only to word the error).
    const SweepPoint* at = row.index < points.size() && points[row.index].key == row.key
                               ? &points[row.index]
                               : nullptr;
    if (at == nullptr) {
      for (const SweepPoint& p : points) {
        if (p.key == row.key) at = &p;
      }
    }
    if (at == nullptr) {
      throw MergeError(shard.dir + ": a row of '" + row.key + "', no point of the experiment");
    }
    const SweepPoint& p = *at;
    if (row.index != p.index) {
      throw MergeError(shard.dir + ": the row of " + p.key + " has index " +
                       std::to_string(row.index) + ", the experiment's is " +
                       std::to_string(p.index));
    }
    if (!in_shard(p.index, spec)) {
      throw MergeError(shard.dir + ": holds point " + point_name(p) + ", which is not in shard " +
                       shard_text(spec) + " (index % " + std::to_string(spec.n) +
                       " == " + std::to_string(spec.k - 1) + ")");
    }
    if (row.digest != p.digest) {
      throw MergeError(shard.dir + ": point " + point_name(p) + " is stale (digest " + row.digest +
                       ", the experiment's " + p.digest + "); " + resume_hint(shard));
    }
    if (!seen.insert(p.index).second) {
      throw MergeError(shard.dir + ": point " + point_name(p) + " has two rows");
    }
  }
  std::vector<const SweepPoint*> missing;
  for (const SweepPoint* p : mine) {
    if (seen.count(p->index) == 0) missing.push_back(p);
  }
  if (!missing.empty()) {
    throw MergeError(
        shard.dir + ": shard " + shard_text(spec) + " is incomplete: " +
        std::to_string(missing.size()) + " of its " + std::to_string(mine.size()) +
        (missing.size() == 1 ? " points has no row (first: " : " points have no row (first: ") +
        point_name(*missing.front()) + "); " + resume_hint(shard));
  }
}

}  // namespace ffteleop
