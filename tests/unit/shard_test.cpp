// Sweeps split over machines (lab/sweep/shard, docs/cluster.md): the shard
// rule, the manifest, the merge's checks of a set of folders and of each
// folder's rows; the results store's timing file and the read-only reader and
// writer the merge uses (lab/sweep/sweep_results).
#include "lab/sweep/shard.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "common/edge/config/scenario_io.hpp"
#include "ffteleop/version.hpp"
#include "lab/sweep/sweep_merge.hpp"
#include "lab/sweep/sweep_results.hpp"

namespace ffteleop {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSweep = R"(
name: "small"
controllers: "direct"
controllers: "tuning"
scenario { simulation { duration_s: 5 } }
axis {
  name: "round_trip_delay_s"
  set { field: "link.forward_delay_s" scale: 0.5 }
  set { field: "link.backward_delay_s" scale: 0.5 }
  values: [0, 0.1, 0.2, 0.3, 0.4]
}
)";

class Shards : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ffteleop-shard-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "exp.pbtxt") << kSweep;
    experiment_ = load_experiment((dir_ / "exp.pbtxt").string());
  }
  void TearDown() override { fs::remove_all(dir_); }

  const std::vector<SweepPoint>& points() const { return experiment_.points; }

  ShardManifest manifest(ShardSpec spec) const {
    ShardManifest m;
    m.experiment = experiment_.name;
    m.shard = spec;
    m.version = "0.9.0";
    m.file = "exp.pbtxt";
    m.command = "ffteleop sweep exp.pbtxt --shard " + shard_text(spec);
    m.points = points().size();
    m.experiment_digest = experiment_digest(points());
    const auto mine = shard_points(points(), spec);
    m.shard_points = mine.size();
    m.shard_digest = points_digest(mine);
    return m;
  }

  std::vector<ShardFolder> folders(std::size_t n) const {
    std::vector<ShardFolder> set;
    for (std::size_t k = 1; k <= n; ++k)
      set.push_back({"shard-" + std::to_string(k), manifest({k, n})});
    return set;
  }

  // The rows a complete shard holds.
  std::vector<StoredRowId> rows_of(ShardSpec spec) const {
    std::vector<StoredRowId> rows;
    for (const SweepPoint* p : shard_points(points(), spec))
      rows.push_back({p->index, p->key, p->digest});
    return rows;
  }

  static std::string message_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const MergeError& e) {
      return e.what();
    }
    return "";
  }

  std::string read(const fs::path& path) const {
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  fs::path dir_;
  Experiment experiment_;
};

TEST(ShardSpecText, KOfNInRange) {
  const ShardSpec s = parse_shard_spec("3/8");
  EXPECT_EQ(s.k, 3U);
  EXPECT_EQ(s.n, 8U);
  EXPECT_EQ(shard_text(s), "3/8");
  EXPECT_EQ(parse_shard_spec("10000/10000").n, 10000U);
  EXPECT_EQ(parse_shard_spec("1/1").k, 1U);
  for (const char* bad : {"0/4", "5/4", "1/0", "1/10001", "a/b", "2", "1/4/5", "-1/4", " 1/4", "1/",
                          "/4", "", "1.5/4"}) {
    EXPECT_THROW(parse_shard_spec(bad), ConfigError) << bad;
  }
  try {
    parse_shard_spec("5/4");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "--shard 5/4: K must be in [1, N]");
  }
}

TEST(ShardRule, EveryIndexInExactlyOneShardAndSharesEven) {
  for (const std::size_t n : {1UL, 2UL, 3UL, 7UL, 153UL, 10000UL}) {
    for (std::size_t i = 0; i < 400; ++i) {
      std::size_t owners = 0;
      for (std::size_t k = 1; k <= n; ++k) owners += in_shard(i, {k, n}) ? 1 : 0;
      ASSERT_EQ(owners, 1U) << "index " << i << " of N " << n;
      EXPECT_TRUE(in_shard(i, {i % n + 1, n})) << "index % N == K - 1";
    }
  }
}

TEST_F(Shards, SharesPartitionThePointsInOrder) {
  ASSERT_EQ(points().size(), 10U);
  std::set<std::size_t> seen;
  for (std::size_t k = 1; k <= 4; ++k) {
    const auto mine = shard_points(points(), {k, 4});
    EXPECT_GE(mine.size(), 2U);
    EXPECT_LE(mine.size(), 3U) << "shares differ by at most one point";
    for (std::size_t i = 0; i < mine.size(); ++i) {
      EXPECT_EQ(mine[i]->index, k - 1 + 4 * i);
      EXPECT_TRUE(seen.insert(mine[i]->index).second);
    }
  }
  EXPECT_EQ(seen.size(), points().size());
  // More shards than points: some are empty, which is allowed.
  EXPECT_TRUE(shard_points(points(), {11, 12}).empty());
}

TEST_F(Shards, ExperimentDigestFollowsEveryPointsKeyAndDigest) {
  const std::string d = experiment_digest(points());
  EXPECT_EQ(d.size(), 16U);
  EXPECT_EQ(d, experiment_digest(load_experiment((dir_ / "exp.pbtxt").string()).points));
  std::vector<SweepPoint> changed = points();
  changed[7].digest[0] = changed[7].digest[0] == '0' ? '1' : '0';
  EXPECT_NE(experiment_digest(changed), d);
  changed = points();
  changed.pop_back();
  EXPECT_NE(experiment_digest(changed), d);
  Experiment idealized = experiment_;
  mark_idealized(idealized);
  EXPECT_NE(experiment_digest(idealized.points), d) << "--idealized points are others";
}

TEST_F(Shards, ManifestRoundTripsAndRefusesBadText) {
  ShardManifest m = manifest({2, 4});
  m.mode = "live";
  m.idealized = true;
  m.command = "ffteleop sweep \"a b\".pbtxt --shard 2/4";
  const std::string json = manifest_json(m);
  EXPECT_NE(json.find("\"rule\": \"index % shards == shard - 1\""), std::string::npos);
  const ShardManifest back = parse_manifest(json, "x/shard.json");
  EXPECT_EQ(back.experiment, m.experiment);
  EXPECT_EQ(shard_text(back.shard), "2/4");
  EXPECT_EQ(back.mode, "live");
  EXPECT_TRUE(back.idealized);
  EXPECT_EQ(back.version, m.version);
  EXPECT_EQ(back.file, m.file);
  EXPECT_EQ(back.command, m.command);
  EXPECT_EQ(back.points, m.points);
  EXPECT_EQ(back.experiment_digest, m.experiment_digest);
  EXPECT_EQ(back.shard_points, m.shard_points);
  EXPECT_EQ(back.shard_digest, m.shard_digest);

  EXPECT_EQ(
      message_of([] { parse_manifest("{", "d/shard.json"); }).rfind("d/shard.json: not JSON", 0),
      0U);
  std::string no_digest = json;
  no_digest.replace(no_digest.find("\"shard_digest\""), 1, "\"x");
  EXPECT_EQ(message_of([&] { parse_manifest(no_digest, "d/shard.json"); }),
            "d/shard.json: no \"shard_digest\"");
  std::string bad_k = json;
  bad_k.replace(bad_k.find("\"shard\": 2"), 10, "\"shard\": 5");
  EXPECT_NE(message_of([&] { parse_manifest(bad_k, "d/shard.json"); }).find("5/4 is not K/N"),
            std::string::npos);
  std::string text_k = json;
  text_k.replace(text_k.find("\"shard\": 2"), 10, "\"shard\": \"2\"");
  EXPECT_EQ(message_of([&] { parse_manifest(text_k, "d/shard.json"); }),
            "d/shard.json: \"shard\" is not a count");
}

TEST_F(Shards, ACompleteSetPasses) {
  EXPECT_NO_THROW(check_shard_set(folders(4)));
  EXPECT_NO_THROW(check_shard_set(folders(1)));
  std::vector<ShardFolder> shuffled = folders(3);
  std::swap(shuffled[0], shuffled[2]);
  EXPECT_NO_THROW(check_shard_set(shuffled)) << "any order";
}

TEST_F(Shards, ASetWithAShardMissingTwiceOrFromElsewhereIsRefused) {
  EXPECT_EQ(message_of([] { check_shard_set({}); }), "no shard folders given");

  std::vector<ShardFolder> set = folders(4);
  set.erase(set.begin() + 2);
  EXPECT_EQ(message_of([&] { check_shard_set(set); })
                .rfind("shard 3 of 4 missing (3 folders given, e.g. shard-1): run `ffteleop sweep "
                       "exp.pbtxt --shard 3/4 --out DIR`",
                       0),
            0U)
      << message_of([&] { check_shard_set(set); });
  set.erase(set.begin());
  EXPECT_EQ(message_of([&] { check_shard_set(set); }).rfind("shards 1, 3 of 4 missing", 0), 0U);

  set = folders(4);
  set.push_back({"again", manifest({2, 4})});
  EXPECT_EQ(message_of([&] { check_shard_set(set); }), "again: shard 2/4 again (also shard-2)");

  set = folders(4);
  set[3] = {"other-n", manifest({4, 5})};
  EXPECT_EQ(message_of([&] { check_shard_set(set); }),
            "other-n: shard 4/5, but shard-1 is shard 1/4 (a different number of shards)");

  set = folders(4);
  set[1].manifest.experiment_digest = "0123456789abcdef";
  EXPECT_EQ(message_of([&] { check_shard_set(set); }).rfind("shard-2: a different experiment", 0),
            0U);
  set = folders(4);
  set[1].manifest.experiment = "other";
  EXPECT_EQ(message_of([&] { check_shard_set(set); }),
            "shard-2: experiment 'other', but shard-1 is of 'small'");
  set = folders(4);
  set[2].manifest.mode = "live";
  EXPECT_EQ(message_of([&] { check_shard_set(set); }),
            "shard-3: live points, but shard-1 holds offline ones");
  set = folders(4);
  set[2].manifest.version = "0.8.0";
  EXPECT_EQ(message_of([&] { check_shard_set(set); }).rfind("shard-3: made by ffteleop 0.8.0", 0),
            0U);
  set = folders(2);
  set[1].manifest.idealized = true;
  EXPECT_EQ(message_of([&] { check_shard_set(set); }).rfind("shard-2: --idealized", 0), 0U);
}

TEST_F(Shards, AFolderMustHoldItsWholeShareWithTheExperimentsDigests) {
  const ShardFolder shard{"d2", manifest({2, 3})};
  const auto rows = rows_of({2, 3});
  ASSERT_EQ(rows.size(), 3U);  // points 1, 4, 7
  EXPECT_NO_THROW(check_shard_rows(shard, points(), rows));

  auto missing = rows;
  missing.erase(missing.begin() + 1);
  EXPECT_EQ(message_of([&] { check_shard_rows(shard, points(), missing); }),
            "d2: shard 2/3 is incomplete: 1 of its 3 points has no row (first: 4 "
            "(direct|round_trip_delay_s=0.2)); complete it with `ffteleop sweep exp.pbtxt --shard "
            "2/3 --out d2` (it resumes)");

  auto stale = rows;
  stale[2].digest = "0123456789abcdef";
  EXPECT_EQ(message_of([&] { check_shard_rows(shard, points(), stale); })
                .rfind("d2: point 7 (tuning|round_trip_delay_s=0.3) is stale (digest "
                       "0123456789abcdef, the experiment's ",
                       0),
            0U)
      << message_of([&] { check_shard_rows(shard, points(), stale); });

  auto foreign = rows;
  foreign.push_back({0, points()[0].key, points()[0].digest});
  EXPECT_EQ(message_of([&] { check_shard_rows(shard, points(), foreign); }),
            "d2: holds point 0 (direct|round_trip_delay_s=0), which is not in shard 2/3 (index % "
            "3 == 1)");

  auto unknown = rows;
  unknown.push_back({99, "direct|round_trip_delay_s=9", "0123456789abcdef"});
  EXPECT_EQ(message_of([&] { check_shard_rows(shard, points(), unknown); }),
            "d2: a row of 'direct|round_trip_delay_s=9', no point of the experiment");

  auto twice = rows;
  twice.push_back(rows[0]);
  EXPECT_EQ(message_of([&] { check_shard_rows(shard, points(), twice); }),
            "d2: point 1 (tuning|round_trip_delay_s=0) has two rows");

  auto moved = rows;
  moved[0].index = 3;
  EXPECT_NE(message_of([&] { check_shard_rows(shard, points(), moved); }).find("has index 3"),
            std::string::npos);

  ShardFolder wrong = shard;
  wrong.manifest.shard_digest = "0123456789abcdef";
  EXPECT_NE(message_of([&] {
              check_shard_rows(wrong, points(), rows);
            }).find("not the experiment's share 2/3"),
            std::string::npos);
}

SweepOutcome outcome(double rise_s, double wall_s) {
  SweepOutcome o;
  o.metrics.rise_time_s = rise_s;
  o.wall_time_s = wall_s;
  return o;
}

TEST_F(Shards, RunTimeGoesToTimingCsvNotToTheRows) {
  const SweepTable table(experiment_);
  EXPECT_EQ(table.csv_header().find("wall_time"), std::string::npos);
  EXPECT_EQ(table.csv_row(points()[0], outcome(1, 0.5)), table.csv_row(points()[0], outcome(1, 9)));
  EXPECT_EQ(table.json_row(points()[0], outcome(1, 0.5)),
            table.json_row(points()[0], outcome(1, 9)));
  const std::string out = (dir_ / "out").string();
  {
    SweepStore store(out, table.csv_header(), points());
    for (const std::size_t i : {2UL, 0UL}) {
      const SweepOutcome o = outcome(1, 0.25 * static_cast<double>(i + 1));
      store.append(points()[i], table.csv_row(points()[i], o), table.json_row(points()[i], o),
                   o.wall_time_s);
    }
    store.append(points()[1], table.csv_row(points()[1], outcome(1, 0)),
                 table.json_row(points()[1], outcome(1, 0)));  // no time given
  }
  EXPECT_EQ(read(dir_ / "out" / "timing.csv"),
            "index,key,digest,wall_time_s\n2," + points()[2].key + "," + points()[2].digest +
                ",0.75\n0," + points()[0].key + "," + points()[0].digest + ",0.25\n1," +
                points()[1].key + "," + points()[1].digest + ",\n");
  // A rerun keeps the times of the rows it reuses, in point order.
  SweepStore again(out, table.csv_header(), points());
  EXPECT_EQ(again.rows_reused(), 3U);
  again.finalize();
  EXPECT_EQ(read(dir_ / "out" / "timing.csv"),
            "index,key,digest,wall_time_s\n0," + points()[0].key + "," + points()[0].digest +
                ",0.25\n1," + points()[1].key + "," + points()[1].digest + ",\n2," +
                points()[2].key + "," + points()[2].digest + ",0.75\n");
}

TEST_F(Shards, AShardsStoreKeepsOnlyItsShare) {
  const SweepTable table(experiment_);
  const std::string out = (dir_ / "out").string();
  {
    SweepStore store(out, table.csv_header(), points());
    for (const SweepPoint& p : points()) {
      store.append(p, table.csv_row(p, outcome(1, 0.1)), table.json_row(p, outcome(1, 0.1)));
    }
  }
  const auto mine = shard_points(points(), {1, 3});
  SweepStore store(out, table.csv_header(), mine);
  EXPECT_EQ(store.rows_reused(), mine.size());
  EXPECT_EQ(store.rows_discarded(), points().size() - mine.size());
  const StoredResults stored = read_stored_results(out, table.csv_header());
  ASSERT_TRUE(stored.header_matches);
  ASSERT_EQ(stored.rows.size(), mine.size());
  for (std::size_t i = 0; i < mine.size(); ++i) EXPECT_EQ(stored.rows[i].index, mine[i]->index);
}

TEST_F(Shards, MergedFilesEqualTheSingleStoresByteForByte) {
  const SweepTable table(experiment_);
  const std::string single = (dir_ / "single").string();
  {
    SweepStore store(single, table.csv_header(), points());
    for (auto it = points().rbegin(); it != points().rend(); ++it) {  // any completion order
      const SweepOutcome o = outcome(static_cast<double>(it->index), 0.01);
      store.append(*it, table.csv_row(*it, o), table.json_row(*it, o), o.wall_time_s);
    }
    store.finalize();
  }
  std::vector<StoredRow> rows;
  for (std::size_t k = 1; k <= 3; ++k) {
    const std::string dir = (dir_ / ("shard-" + std::to_string(k))).string();
    const auto mine = shard_points(points(), {k, 3});
    {
      SweepStore store(dir, table.csv_header(), mine);
      for (const SweepPoint* p : mine) {
        const SweepOutcome o = outcome(static_cast<double>(p->index), 0.01);
        store.append(*p, table.csv_row(*p, o), table.json_row(*p, o), o.wall_time_s);
      }
      store.finalize();
    }
    for (StoredRow& r : read_stored_results(dir, table.csv_header()).rows) rows.push_back(r);
  }
  const std::string merged = (dir_ / "merged").string();
  write_sweep_results(merged, table.csv_header(), rows);
  for (const char* f : {"results.csv", "results.jsonl", "timing.csv"}) {
    EXPECT_EQ(read(dir_ / "merged" / f), read(dir_ / "single" / f)) << f;
  }
  EXPECT_EQ(read_stored_results(merged, "index,other").header_matches, false);
}

TEST_F(Shards, MergeChecksTheFoldersBeforeWritingOut) {
  const SweepTable table(experiment_);
  std::vector<std::string> dirs;
  for (std::size_t k = 1; k <= 2; ++k) {
    const fs::path dir = dir_ / ("shard-" + std::to_string(k));
    const auto mine = shard_points(points(), {k, 2});
    SweepStore store(dir.string(), table.csv_header(), mine);
    for (const SweepPoint* p : mine) {
      store.append(*p, table.csv_row(*p, outcome(1, 0)), table.json_row(*p, outcome(1, 0)));
    }
    fs::copy_file(dir_ / "exp.pbtxt", dir / "experiment.pbtxt");
    ShardManifest m = manifest({k, 2});
    m.version = kVersion;
    std::ofstream(dir / kShardManifestFile) << manifest_json(m);
    dirs.push_back(dir.string());
  }
  const std::string out = (dir_ / "merged").string();
  EXPECT_NE(message_of([&] { merge_shards(out, {dirs[0]}); }).find("shard 2 of 2 missing"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(out)) << "nothing written";
  // A row lost from shard 2: incomplete.
  const fs::path csv = dir_ / "shard-2" / "results.csv";
  const std::string full = read(csv);
  std::ofstream(csv, std::ios::binary) << full.substr(0, full.rfind('\n', full.size() - 2) + 1);
  EXPECT_NE(message_of([&] { merge_shards(out, dirs); }).find("shard 2/2 is incomplete"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(out)) << "nothing written";
  std::ofstream(csv, std::ios::binary) << full;
  const MergedSweep merged = merge_shards(out, dirs);
  EXPECT_EQ(merged.rows, points().size());
  EXPECT_EQ(merged.experiment.name, "small");
  EXPECT_EQ(read(dir_ / "merged" / "experiment.pbtxt"), read(dir_ / "exp.pbtxt"));
  EXPECT_NE(message_of([&] { merge_shards(dirs[0], dirs); }).find("is OUT itself"),
            std::string::npos);
}

}  // namespace
}  // namespace ffteleop
