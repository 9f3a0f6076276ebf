// The report of one run directory: its curves from generations.csv and
// timings.csv, and its champion (champions/best.json) drawn.

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "report/Page.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Dmm.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/run/RunFiles.hpp"
#include "sinew/v1/wire.pb.h"

namespace sinew::master::report {
namespace {

namespace fs = std::filesystem;

std::string controller_name(const v1::ExperimentConfig& config) {
  const auto& s = config.scenario();
  if (s.has_task())
    return "benchmark task " + v1::BenchmarkTaskConfig::Kind_Name(s.task().kind());
  if (s.controller().has_network()) {
    return "NEAT network, " +
           v1::NetworkControllerConfig::Mapping_Name(s.controller().network().mapping()) +
           " mapping";
  }
  return "DMM (one sinusoid drives every muscle group)";
}

const v1::DmmConfig* dmm_config(const v1::ExperimentConfig& config) {
  const auto& c = config.scenario().controller();
  if (c.has_dmm())
    return &c.dmm();
  if (c.has_network() && c.network().mapping() != v1::NetworkControllerConfig::ANN)
    return &c.network().dmm();
  return nullptr;
}

// champions/best.json, or nothing if the run has none yet.
bool read_champion(const fs::path& file, v1::ChampionRecord& out) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return false;
  std::stringstream text;
  text << in.rdbuf();
  const auto status = google::protobuf::util::JsonStringToMessage(text.str(), &out);
  if (!status.ok())
    throw Error(file.string() + ": not a champion record: " + status.ToString());
  return true;
}

Section overview(const fs::path& dir, const v1::ExperimentConfig& config,
                 const CsvTable& generations, const v1::ChampionRecord* champion) {
  std::vector<std::vector<std::string>> rows = {
      {"config name", config.name()},
      {"seed", std::to_string(config.seed())},
      {"algorithm", config.has_neat() ? "NEAT" : "genetic algorithm (chapter 6)"},
      {"controller", controller_name(config)},
      {"generations recorded",
       std::to_string(generations.rows.size()) + " of " + std::to_string(config.generations())},
  };
  // generations.csv counts evaluations cumulatively.
  const double evaluations =
      generations.rows.empty() ? 0 : generations.number(generations.rows.size() - 1, "evaluations");
  rows.push_back({"evaluations", format_number(evaluations, 12)});
  if (champion != nullptr) {
    rows.push_back({"best fitness", format_number(champion->fitness(), 8) + " (generation " +
                                        std::to_string(champion->generation()) + ", individual " +
                                        std::to_string(champion->individual()) + ")"});
    for (const auto& m : champion->metrics())
      rows.push_back({"champion's " + m.name(), format_number(m.value(), 6)});
  }
  Section s{"run", "Run", "", "", {}};
  s.text = "From " + dir.string() +
           ": config.yaml, generations.csv, timings.csv and champions/best.json. Check the "
           "champion with: sinew-eval --config " +
           RunFiles(dir).config().string() + " --champion " + RunFiles(dir).best().string();
  s.html = html_table({"", ""}, rows);
  return s;
}

Section fitness_section(const v1::ExperimentConfig& config) {
  Section s{"fitness", "Fitness and outcomes", "", "", {}};
  s.charts.push_back(chart("fitness", "run_fitness", "Fitness per generation",
                           "The generation's best, mean and median fitness (generations.csv)."));
  s.charts.push_back(chart("outcomes", "run_outcomes", "Unstable, invalid and failed evaluations",
                           "Each scores fitness 0: unstable, the simulation blew up; invalid, "
                           "the genome does not fit the scenario; failed, given up after "
                           "dispatch.max_attempts (the reasons are in failures.csv)."));
  if (!config.scenario().has_task()) {
    s.charts.push_back(chart("height", "run_height", "Torso height",
                             "Mean torso height over an evaluation, of the generation's best "
                             "individual and the population's mean."));
  }
  return s;
}

Section neat_section(const fs::path& dir, Json& datasets) {
  Section s{"neat", "Species and network size", "", "", {}};
  if (fs::exists(RunFiles(dir).species())) {
    datasets["species"] = csv_rows(read_csv(RunFiles(dir).species()));
    s.charts.push_back(chart("species", "run_species_stacked", "Species",
                             "Each species' size (genomes) in each generation, stacked, by "
                             "species id (species.csv)."));
  } else {
    s.charts.push_back(chart("species", "run_species", "Species",
                             "The number of species in each generation. This run has no "
                             "species.csv (it predates it), so the sizes of each species are "
                             "not known and the chart is not stacked by species."));
  }
  s.charts.push_back(chart("network_size", "run_network_size", "The champion's network size",
                           "Enabled connections and hidden nodes of each generation's best."));
  return s;
}

// --- The champion's network ------------------------------------------------

struct Placed {
  double x = 0, y = 0;
};

// Inputs and the bias on the left, outputs on the right, hidden neurons
// between at their depth: the longest path to them from an input over the
// enabled feed-forward links (a DAG: a link that would close a cycle is
// marked recurrent).
std::map<std::uint32_t, Placed> layout(const v1::NeatGenome& g) {
  std::map<std::uint32_t, int> depth;  // hidden neurons only
  for (const auto& n : g.neurons()) {
    if (n.type() == v1::NeatNeuronGene::HIDDEN)
      depth[n.id()] = 1;
  }
  const auto depth_of = [&](std::uint32_t id) {
    const auto it = depth.find(id);
    return it == depth.end() ? 0 : it->second;
  };
  for (std::size_t pass = 0; pass <= depth.size(); ++pass) {
    bool changed = false;
    for (const auto& l : g.links()) {
      const auto to = depth.find(l.to());
      if (!l.enabled() || l.recurrent() || to == depth.end() || to->second > depth_of(l.from()))
        continue;
      to->second = depth_of(l.from()) + 1;
      changed = true;
    }
    if (!changed)
      break;
  }
  int deepest = 0;
  for (const auto& n : g.neurons()) {
    if (n.type() == v1::NeatNeuronGene::HIDDEN)
      deepest = std::max(deepest, depth_of(n.id()));
  }
  // Columns: 0 inputs and bias, 1..deepest hidden, deepest + 1 outputs.
  std::map<int, std::vector<std::uint32_t>> columns;
  for (const auto& n : g.neurons()) {
    const bool left = n.type() == v1::NeatNeuronGene::INPUT || n.type() == v1::NeatNeuronGene::BIAS;
    const int column = left                                     ? 0
                       : n.type() == v1::NeatNeuronGene::OUTPUT ? deepest + 1
                                                                : depth_of(n.id());
    columns[column].push_back(n.id());
  }
  std::map<std::uint32_t, Placed> at;
  for (const auto& [column, ids] : columns) {
    for (std::size_t i = 0; i < ids.size(); ++i) {
      at[ids[i]] = {static_cast<double>(column) / (deepest + 1),
                    ids.size() == 1
                        ? 0.5
                        : 1.0 - static_cast<double>(i) / static_cast<double>(ids.size() - 1)};
    }
  }
  return at;
}

std::string role_of(v1::NeatNeuronGene::Type t) {
  switch (t) {
    case v1::NeatNeuronGene::INPUT:
      return "input";
    case v1::NeatNeuronGene::BIAS:
      return "bias";
    case v1::NeatNeuronGene::OUTPUT:
      return "output";
    default:
      return "hidden";
  }
}

// The points a link's line passes near (drawn as a basis curve): straight
// forward links, a bowed curve for recurrent links, a loop for a self-loop.
std::vector<Placed> link_path(const Placed& a, const Placed& b, bool recurrent, bool self) {
  if (self) {
    return {a, {a.x - 0.035, a.y + 0.05}, {a.x, a.y + 0.09}, {a.x + 0.035, a.y + 0.05}, a};
  }
  if (!recurrent && b.x > a.x)
    return {a, b};
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len = std::max(1e-9, std::hypot(dx, dy));
  const double bow = 0.12;
  const Placed mid{(a.x + b.x) / 2 - dy / len * bow, (a.y + b.y) / 2 + dx / len * bow};
  return {a, mid, b};
}

Section network_section(const v1::NeatGenome& g, Json& datasets) {
  const auto at = layout(g);
  Json nodes = Json::array();
  int hidden = 0;
  for (const auto& n : g.neurons()) {
    const std::string role = role_of(n.type());
    hidden += role == "hidden" ? 1 : 0;
    const std::string label = role == "input"    ? "i" + std::to_string(n.id())
                              : role == "bias"   ? "bias"
                              : role == "output" ? "o" + std::to_string(n.id() - g.inputs() - 1)
                                                 : "h" + std::to_string(n.id());
    nodes.push_back({{"id", n.id()},
                     {"role", role},
                     {"label", label},
                     {"activation", role == "input" || role == "bias"
                                        ? ""
                                        : v1::NeatNeuronGene::Activation_Name(n.activation())},
                     {"x", at.at(n.id()).x},
                     {"y", at.at(n.id()).y}});
  }
  Json edges = Json::array();
  int links = 0, recurrent = 0, disabled = 0;
  for (const auto& l : g.links()) {
    if (!l.enabled() || !at.contains(l.from()) || !at.contains(l.to())) {
      ++disabled;
      continue;
    }
    const bool self = l.from() == l.to();
    const std::string kind = self ? "self-loop" : l.recurrent() ? "recurrent" : "forward";
    recurrent += kind == "forward" ? 0 : 1;
    const auto path = link_path(at.at(l.from()), at.at(l.to()), l.recurrent(), self);
    for (std::size_t k = 0; k < path.size(); ++k) {
      edges.push_back({{"link", links},
                       {"order", k},
                       {"x", path[k].x},
                       {"y", path[k].y},
                       {"from", l.from()},
                       {"to", l.to()},
                       {"weight", l.weight()},
                       {"magnitude", std::abs(l.weight())},
                       {"kind", kind}});
    }
    ++links;
  }
  datasets["network_nodes"] = std::move(nodes);
  datasets["network_edges"] = std::move(edges);
  Section s{"network", "The champion's network", "", "", {}};
  s.text = std::to_string(g.inputs()) + " inputs (i), the bias, " + std::to_string(g.outputs()) +
           " outputs (o) and " + std::to_string(hidden) + " hidden nodes (h, by id); " +
           std::to_string(links) + " enabled links, " + std::to_string(recurrent) +
           " of them recurrent; " + std::to_string(disabled) +
           " disabled links are not drawn. Inputs are in docs/controllers.md's order.";
  s.charts.push_back(chart("network", "run_network", "Network of champions/best.json",
                           "Links coloured by weight (red negative, blue positive), wider for "
                           "a larger |weight|; recurrent links curved and dashed, self-loops "
                           "drawn as loops."));
  return s;
}

// --- The champion's muscle groups (fig. 6.2) --------------------------------

Section muscle_section(const v1::DmmConfig& cfg, const std::vector<MuscleNode>& nodes, int groups,
                       Json& datasets) {
  const int per_group = cfg.nodes_per_group();
  Json points = Json::array();
  Json curves = Json::array();
  const double lo = std::min(cfg.mu_min(), -1.0), hi = std::max(cfg.mu_max(), 1.0);
  constexpr int kCircle = 64, kSamples = 80;
  for (int g = 0; g < groups; ++g) {
    for (int k = 0; k <= kCircle; ++k) {
      const double a = 2 * std::numbers::pi * k / kCircle;
      points.push_back(
          {{"group", g}, {"kind", "circle"}, {"order", k}, {"x", std::cos(a)}, {"y", std::sin(a)}});
    }
    for (int i = 0; i < per_group; ++i) {
      const MuscleNode& n = nodes[static_cast<std::size_t>(g * per_group + i)];
      points.push_back({{"group", g},
                        {"kind", "node"},
                        {"node", i},
                        {"x", std::cos(n.theta)},
                        {"y", std::sin(n.theta)},
                        {"theta_degrees", n.theta * 180 / std::numbers::pi},
                        {"alpha", n.alpha},
                        {"mu", n.mu},
                        {"sigma", std::sqrt(n.sigma2)}});
      for (int k = 0; k <= kSamples; ++k) {
        const double x = lo + (hi - lo) * k / kSamples;
        curves.push_back({{"group", g},
                          {"node", i},
                          {"input", x},
                          {"activation", muscle_activation(n, x, cfg.activation())}});
      }
    }
  }
  datasets["muscle_nodes"] = std::move(points);
  datasets["muscle_curves"] = std::move(curves);
  Section s{"muscles", "The champion's muscle groups", "", "", {}};
  s.text = std::to_string(groups) + " muscle groups of " + std::to_string(per_group) +
           " nodes (one group per 2-DOF joint). A node pulls along its angle theta with "
           "strength a(x) = alpha exp(-(x - mu)^2 / (2 sigma^2)) of its input x.";
  s.charts.push_back(chart("muscles", "run_muscles", "Muscle nodes on the unit circle",
                           "As the dissertation's fig. 6.2: each node at its angle theta "
                           "around the joint, sized by alpha; the tooltip gives mu and sigma."));
  s.charts.push_back(chart("muscle_curves", "run_muscle_curves", "Activation curves",
                           "Each node's activation against its input."));
  return s;
}

void add_champion_sections(const v1::ExperimentConfig& config, const v1::ChampionRecord& champion,
                           Page& page) {
  const auto& genome = champion.genome();
  if (genome.has_neat())
    page.sections.push_back(network_section(genome.neat(), page.datasets));
  const v1::DmmConfig* dmm = dmm_config(config);
  if (dmm == nullptr || genome.genes().empty())
    return;
  const int block = dmm->nodes_per_group() * kDmmGenesPerNode;
  const int groups = genome.genes_size() / block;
  std::vector<MuscleNode> nodes;
  if (genome.genes_size() % block != 0 ||
      !decode_dmm({genome.genes().data(), static_cast<std::size_t>(genome.genes_size())}, groups,
                  dmm->nodes_per_group(), nodes)) {
    throw Error("champions/best.json: its " + std::to_string(genome.genes_size()) +
                " genes are not muscle groups of " + std::to_string(dmm->nodes_per_group()) +
                " nodes");
  }
  page.sections.push_back(muscle_section(*dmm, nodes, groups, page.datasets));
}

}  // namespace

Page run_page(const fs::path& dir) {
  const v1::ExperimentConfig config = load_experiment(RunFiles(dir).config());
  const CsvTable generations = read_csv(RunFiles(dir).generations());
  v1::ChampionRecord champion;
  const bool has_champion = read_champion(RunFiles(dir).best(), champion);

  Page page;
  page.title = "Run " + directory_name(dir);
  page.subtitle = controller_name(config) + ", " +
                  (config.has_neat() ? "NEAT" : "genetic algorithm") + ", seed " +
                  std::to_string(config.seed());
  page.datasets["generations"] = csv_rows(generations);
  page.sections.push_back(overview(dir, config, generations, has_champion ? &champion : nullptr));
  if (generations.rows.empty()) {
    page.sections.back().text += ". No generation is recorded yet: make the report again later.";
    return page;
  }
  page.sections.push_back(fitness_section(config));
  if (config.has_neat())
    page.sections.push_back(neat_section(dir, page.datasets));
  if (has_champion)
    add_champion_sections(config, champion, page);
  if (has_champion && !config.scenario().has_task())
    page.sections.push_back(gait_section(dir, champion, page.datasets));
  if (fs::exists(RunFiles(dir).timings())) {
    page.datasets["timings"] = csv_rows(read_csv(RunFiles(dir).timings()));
    Section s{"timings", "Throughput", "", "", {}};
    s.charts.push_back(chart("throughput", "run_throughput", "Evaluations per second and workers",
                             "From timings.csv, which depends on the machines and is not "
                             "deterministic (generations.csv is)."));
    page.sections.push_back(std::move(s));
  }
  return page;
}

}  // namespace sinew::master::report
