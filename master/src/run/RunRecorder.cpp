#include "sinew/master/run/RunRecorder.hpp"

#include <fcntl.h>
#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>

#include "sinew/common/Error.hpp"
#include "sinew/master/run/Csv.hpp"
#include "sinew/master/run/RunFiles.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

// The CSV schemas. Columns are only ever appended, so old readers still
// find theirs by name.
const char* kGenerationsHeader =
    "generation,evaluations,best_fitness,mean_fitness,median_fitness,worst_fitness,"
    "best_individual,best_distance,best_mean_torso_height,mean_torso_height,unstable,invalid,"
    "failed,best_connections,best_hidden_nodes,species,solved";
const char* kTimingsHeader =
    "generation,wall_seconds,evaluations_per_second,workers,elapsed_seconds,master_seconds,"
    "utilisation";
const char* kFailuresHeader = "generation,individual,reason";
const char* kSpeciesHeader = "generation,species,size";

// Rows of a CSV whose first column (generation) is below `generation`.
long count_rows_before(const fs::path& path, std::uint32_t generation) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  long n = 0;
  while (std::getline(in, line)) {
    std::uint32_t g = 0;
    const auto [ptr, ec] = std::from_chars(line.data(), line.data() + line.size(), g);
    if (ec != std::errc() || g >= generation)
      break;
    ++n;
  }
  return n;
}

}  // namespace

fs::path atomic_temporary(const fs::path& path) {
  return path.string() + ".tmp";
}

void write_file_atomically(const fs::path& path, const std::string& text) {
  const std::string tmp = atomic_temporary(path).string();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw Error(tmp + ": cannot create: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      ::close(fd);
      throw Error(tmp + ": cannot write: " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0)
    throw Error(tmp + ": cannot sync: " + std::strerror(errno));
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec)
    throw Error(path.string() + ": cannot replace: " + ec.message());
}

std::string champion_json(const v1::ChampionRecord& record) {
  std::string json;
  google::protobuf::util::JsonPrintOptions opts;
  opts.add_whitespace = true;
  opts.preserve_proto_field_names = true;
  opts.always_print_primitive_fields = true;
  auto status = google::protobuf::util::MessageToJsonString(record, &json, opts);
  if (!status.ok())
    throw Error("cannot encode a champion as JSON: " + status.ToString());
  return json;
}

// Starts a new file with `header`, or, when `keep_rows` >= 0, keeps the
// header and the first keep_rows rows of an existing one (a resumed run).
RunRecorder::Csv::Csv(const fs::path& path, const std::string& header, long keep_rows)
    : path_(path) {
  std::string kept = header + "\n";
  if (keep_rows >= 0) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    std::getline(in, line);
    if (line != header)
      throw Error(path.string() + ": not the expected CSV header");
    for (long i = 0; i < keep_rows && std::getline(in, line); ++i)
      kept += line + "\n";
  }
  write_file_atomically(path, kept);
  out_.open(path, std::ios::binary | std::ios::app);
  if (!out_)
    throw Error(path.string() + ": cannot open");
}

void RunRecorder::Csv::row(const std::string& line) {
  out_ << line << '\n';
  out_.flush();
  if (!out_)
    throw Error(path_.string() + ": write failed");
}

RunRecorder::RunRecorder(const fs::path& dir, bool neat, std::optional<std::uint32_t> resume_from)
    : dir_(dir), resume_from_(resume_from) {
  if (dir.empty())
    return;  // records nothing
  fs::create_directories(RunFiles(dir).champions());
  const auto keep = [&](const fs::path& path, const char* header) -> long {
    if (!resume_from)
      return -1;
    // A file of an older schema or none at all (a run from before it
    // existed) starts afresh; generations.csv (below) must be there and match.
    std::ifstream in(path, std::ios::binary);
    std::string line;
    if (!in || !std::getline(in, line) || line != header)
      return -1;
    return count_rows_before(path, *resume_from);
  };
  generations_.emplace(RunFiles(dir).generations(), kGenerationsHeader,
                       resume_from ? static_cast<long>(*resume_from) : -1L);
  timings_.emplace(RunFiles(dir).timings(), kTimingsHeader,
                   keep(RunFiles(dir).timings(), kTimingsHeader));
  failures_.emplace(RunFiles(dir).failures(), kFailuresHeader,
                    keep(RunFiles(dir).failures(), kFailuresHeader));
  if (neat)
    species_.emplace(RunFiles(dir).species(), kSpeciesHeader,
                     keep(RunFiles(dir).species(), kSpeciesHeader));
}

void RunRecorder::generation(const GenerationRow& r) {
  if (!generations_)
    return;
  const std::string network = r.best_size ? std::to_string(r.best_size->connections) + "," +
                                                std::to_string(r.best_size->hidden_nodes) + "," +
                                                std::to_string(r.species)
                                          : std::string(",,");
  generations_->row(std::to_string(r.generation) + "," + std::to_string(r.evaluations) + "," +
                    csv_number(r.best) + "," + csv_number(r.mean) + "," + csv_number(r.median) +
                    "," + csv_number(r.worst) + "," + std::to_string(r.best_individual) + "," +
                    csv_number(r.best_distance) + "," + csv_number(r.best_mean_torso_height) + "," +
                    csv_number(r.mean_torso_height) + "," + std::to_string(r.unstable) + "," +
                    std::to_string(r.invalid) + "," + std::to_string(r.failed) + "," + network +
                    "," + std::to_string(r.solved));
}

void RunRecorder::timing(const TimingRow& r) {
  if (!timings_)
    return;
  timings_->row(std::to_string(r.generation) + "," + csv_number(r.wall_seconds) + "," +
                csv_number(r.evaluations_per_second) + "," + std::to_string(r.workers) + "," +
                csv_number(r.elapsed_seconds) + "," + csv_number(r.master_seconds) + "," +
                csv_number(r.utilisation));
}

void RunRecorder::failure(std::uint32_t generation, std::uint32_t individual, std::string reason) {
  if (!failures_)
    return;
  std::replace(reason.begin(), reason.end(), ',', ';');
  std::replace(reason.begin(), reason.end(), '\n', ' ');
  failures_->row(std::to_string(generation) + "," + std::to_string(individual) + "," + reason);
}

void RunRecorder::species(std::uint32_t generation, const std::vector<SpeciesSize>& sizes) {
  if (!species_)
    return;
  for (const auto& sp : sizes)
    species_->row(std::to_string(generation) + "," + std::to_string(sp.id) + "," +
                  std::to_string(sp.size));
}

void RunRecorder::champion(const v1::ChampionRecord& record, bool best) {
  if (dir_.empty())
    return;
  const std::string json = champion_json(record);
  write_file_atomically(RunFiles(dir_).champion(record.generation()), json);
  if (best)
    write_file_atomically(RunFiles(dir_).best(), json);
}

void RunRecorder::best(const v1::ChampionRecord& record) {
  if (dir_.empty())
    return;
  write_file_atomically(RunFiles(dir_).best(), champion_json(record));
}

void RunRecorder::solver(const v1::ChampionRecord& record) {
  if (dir_.empty())
    return;
  write_file_atomically(RunFiles(dir_).solver(), champion_json(record));
}

void RunRecorder::checkpoint(const v1::RunCheckpoint& state) {
  if (dir_.empty())
    return;
  write_file_atomically(checkpoint_path(), state.SerializeAsString());
}

namespace {

// Bytes of individuals.csv before its first row of generation >= `generation`
// (the whole file if none): where a resumed run cuts it. Reads in blocks.
std::uintmax_t offset_of_generation(const fs::path& path, const std::string& header,
                                    std::uint32_t generation) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!in || !std::getline(in, line) || line != header)
    throw Error(path.string() + ": missing or not the expected CSV header; cannot resume it");
  std::uintmax_t offset = line.size() + 1;
  while (std::getline(in, line)) {
    std::uint32_t g = 0;
    const auto [ptr, ec] = std::from_chars(line.data(), line.data() + line.size(), g);
    if (ec != std::errc() || g >= generation || in.eof())  // a cut-off last row goes too
      break;
    offset += line.size() + 1;
  }
  return offset;
}

void append_integer(std::string& out, std::uint64_t v) {
  char buf[24];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ptr);
}

}  // namespace

void RunRecorder::open_individuals(const std::vector<std::string>& genes,
                                   const std::vector<std::string>& metrics) {
  if (dir_.empty())
    return;
  std::string header = "generation,individual,outcome,fitness";
  for (const auto& g : genes)
    header += "," + g;
  for (const auto& m : metrics)
    header += "," + m;
  const fs::path path = RunFiles(dir_).individuals();
  if (resume_from_) {
    const std::uintmax_t keep = offset_of_generation(path, header, *resume_from_);
    std::error_code ec;
    fs::resize_file(path, keep, ec);
    if (ec)
      throw Error(path.string() + ": cannot cut it for the resumed run: " + ec.message());
  } else {
    write_file_atomically(path, header + "\n");
  }
  individuals_.emplace(path, std::ios::binary | std::ios::app);
  if (!*individuals_)
    throw Error(path.string() + ": cannot open");
  individual_metrics_ = metrics;
}

void RunRecorder::individuals(std::uint32_t generation, std::span<const v1::Genome* const> genomes,
                              std::span<const v1::Result> results) {
  if (!individuals_)
    return;
  std::string& out = row_buffer_;
  out.clear();
  for (std::size_t i = 0; i < results.size(); ++i) {
    const v1::Result& r = results[i];
    append_integer(out, generation);
    out += ',';
    append_integer(out, i);
    out += ',';
    std::string outcome = v1::Outcome_Name(r.outcome());
    if (outcome.starts_with("OUTCOME_"))
      outcome.erase(0, 8);
    std::transform(outcome.begin(), outcome.end(), outcome.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    out += outcome;
    out += ',';
    append_csv_number(out, r.fitness());
    for (double g : genomes[i]->genes()) {
      out += ',';
      append_csv_number(out, g);
    }
    for (const std::string& name : individual_metrics_) {
      out += ',';
      for (const auto& m : r.metrics()) {
        if (m.name() == name) {
          append_csv_number(out, m.value());
          break;
        }
      }
    }
    out += '\n';
  }
  individuals_->write(out.data(), static_cast<std::streamsize>(out.size()));
  individuals_->flush();
  if (!*individuals_)
    throw Error(RunFiles(dir_).individuals().string() + ": write failed");
}

std::vector<GenerationRow> RunRecorder::read_generations(const fs::path& dir) {
  const CsvTable t = read_csv(RunFiles(dir).generations());
  std::vector<GenerationRow> rows(t.rows.size());
  const bool network = t.column("best_connections") >= 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    GenerationRow& r = rows[i];
    r.generation = static_cast<std::uint32_t>(t.number(i, "generation"));
    r.evaluations = static_cast<std::uint64_t>(t.number(i, "evaluations"));
    r.best = t.number(i, "best_fitness");
    r.mean = t.number(i, "mean_fitness");
    r.median = t.number(i, "median_fitness");
    r.worst = t.number(i, "worst_fitness");
    r.best_individual = static_cast<std::size_t>(t.number(i, "best_individual"));
    r.best_distance = t.number(i, "best_distance");
    r.best_mean_torso_height = t.number(i, "best_mean_torso_height");
    r.mean_torso_height = t.number(i, "mean_torso_height");
    r.unstable = static_cast<int>(t.number(i, "unstable"));
    r.invalid = static_cast<int>(t.number(i, "invalid"));
    r.failed = static_cast<int>(t.number(i, "failed"));
    const int links = network ? t.column("best_connections") : -1;
    if (links >= 0 && static_cast<std::size_t>(links) < t.rows[i].size() &&
        !t.rows[i][links].empty()) {
      r.best_size = GenomeSize{static_cast<int>(t.number(i, "best_connections")),
                               static_cast<int>(t.number(i, "best_hidden_nodes"))};
      r.species = static_cast<int>(t.number(i, "species"));
    }
    r.solved = static_cast<int>(t.number(i, "solved"));
  }
  return rows;
}

}  // namespace sinew::master
