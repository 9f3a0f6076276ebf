#include "sinew/master/evolution/neat/Mutation.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace sinew::neat {
namespace {

double clamp_weight(double w, double max_weight) {
  return std::clamp(w, -max_weight, max_weight);
}

// (u1 - u2) x power: MultiNEAT's RandFloatSigned, triangular on [-power, power].
double triangular(Rng& rng, double power) {
  const double u1 = rng.uniform();
  const double u2 = rng.uniform();
  return (u1 - u2) * power;
}

void insert_link(Genome& g, const LinkGene& link) {
  const auto at = std::lower_bound(
      g.links.begin(), g.links.end(), link.innovation,
      [](const LinkGene& l, std::uint32_t innovation) { return l.innovation < innovation; });
  g.links.insert(at, link);
}

void insert_neuron(Genome& g, const NeuronGene& neuron) {
  const auto at = std::lower_bound(g.neurons.begin(), g.neurons.end(), neuron.id,
                                   [](const NeuronGene& n, std::uint32_t id) { return n.id < id; });
  g.neurons.insert(at, neuron);
}

// The genome's links as adjacency over neuron positions: every link (for
// "already linked?") and the non-recurrent, non-loop ones (for cycles).
class Topology {
 public:
  explicit Topology(const Genome& g) : n_(g.neurons.size()) {
    g.link_positions(from_, to_);
    std::vector<std::uint32_t> all_count(n_ + 1, 0);
    std::vector<std::uint32_t> forward_count(n_ + 1, 0);
    for (std::size_t k = 0; k < g.links.size(); ++k) {
      ++all_count[from_[k] + 1];
      if (forward(g.links[k], k))
        ++forward_count[from_[k] + 1];
    }
    for (std::size_t i = 0; i < n_; ++i) {
      all_count[i + 1] += all_count[i];
      forward_count[i + 1] += forward_count[i];
    }
    all_begin_ = all_count;
    forward_begin_ = forward_count;
    all_.resize(g.links.size());
    forward_.resize(forward_count[n_]);
    for (std::size_t k = 0; k < g.links.size(); ++k) {
      all_[all_count[from_[k]]++] = to_[k];
      if (forward(g.links[k], k))
        forward_[forward_count[from_[k]]++] = to_[k];
    }
    stamp_.assign(n_, 0);
  }

  bool linked(std::uint32_t a, std::uint32_t b) const {
    for (std::uint32_t k = all_begin_[a]; k < all_begin_[a + 1]; ++k) {
      if (all_[k] == b)
        return true;
    }
    return false;
  }

  // True if `target` is reachable from `start` over non-recurrent links.
  bool reaches(std::uint32_t start, std::uint32_t target) {
    if (start == target)
      return true;
    ++visit_;
    stack_.clear();
    stack_.push_back(start);
    stamp_[start] = visit_;
    while (!stack_.empty()) {
      const std::uint32_t i = stack_.back();
      stack_.pop_back();
      for (std::uint32_t k = forward_begin_[i]; k < forward_begin_[i + 1]; ++k) {
        const std::uint32_t j = forward_[k];
        if (j == target)
          return true;
        if (stamp_[j] != visit_) {
          stamp_[j] = visit_;
          stack_.push_back(j);
        }
      }
    }
    return false;
  }

 private:
  bool forward(const LinkGene& l, std::size_t k) const {
    return !l.recurrent && from_[k] != to_[k];
  }

  std::size_t n_;
  std::vector<std::uint32_t> from_, to_;
  std::vector<std::uint32_t> all_begin_, all_;
  std::vector<std::uint32_t> forward_begin_, forward_;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint32_t> stack_;
  std::uint32_t visit_ = 0;
};

}  // namespace

bool mutate_weights_multineat(Genome& g, const Settings& s, Rng& rng) {
  const auto& m = s.multineat;
  const double max_weight = s.shared.max_weight();
  const bool severe = rng.chance(m.mutate_weights_severe_prob());
  bool changed = false;
  for (LinkGene& l : g.links) {
    if (!rng.chance(m.weight_mutation_rate()))
      continue;
    const double before = l.weight;
    if (severe) {
      l.weight = rng.uniform(-max_weight, max_weight);
    } else if (rng.chance(m.weight_replacement_rate())) {
      l.weight = clamp_weight(triangular(rng, m.weight_replacement_max_power()), max_weight);
    } else {
      l.weight =
          clamp_weight(l.weight + triangular(rng, m.weight_mutation_max_power()), max_weight);
    }
    changed = changed || l.weight != before;
  }
  return changed;
}

void mutate_weights_stanley(Genome& g, const Settings& s, Rng& rng) {
  const double power = s.stanley.weight_mut_power();
  const double max_weight = s.shared.max_weight();
  const bool severe = rng.uniform() > 0.5;
  const double total = static_cast<double>(g.links.size());
  const double tail_start = total * 0.8;
  double num = 0.0;
  for (LinkGene& l : g.links) {
    double move_above = 0.0;     // u above this: perturb
    double replace_above = 0.0;  // else u above this: replace
    if (severe) {
      move_above = 0.3;
      replace_above = 0.1;
    } else if (total >= 10.0 && num > tail_start) {
      move_above = 0.5;
      replace_above = 0.3;
    }
    const double d = rng.uniform(-power, power);
    const double u = rng.uniform();
    if (u > move_above) {
      l.weight = clamp_weight(l.weight + d, max_weight);
    } else if (u > replace_above) {
      l.weight = clamp_weight(d, max_weight);
    }
    num += 1.0;
  }
}

bool add_neuron(Genome& g, InnovationHistory& history, const Settings& s, Rng& rng) {
  std::vector<std::uint32_t> candidates;
  candidates.reserve(g.links.size());
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    const LinkGene& l = g.links[k];
    if (l.enabled && l.from != g.bias_id() && l.from != l.to)
      candidates.push_back(static_cast<std::uint32_t>(k));
  }
  if (candidates.empty())
    return false;
  const std::size_t k = candidates[rng.below(candidates.size())];
  const LinkGene old = g.links[k];
  if (s.stanley_rules()) {
    g.links[k].enabled = false;
  } else {
    g.links.erase(g.links.begin() + static_cast<std::ptrdiff_t>(k));
  }
  const InnovationHistory::Split split = history.split(old.from, old.to, g);
  insert_neuron(g, {split.neuron, v1::NeatNeuronGene::HIDDEN, s.shared.hidden_activation()});
  insert_link(g, {split.in_link, old.from, split.neuron, 1.0, old.recurrent});
  insert_link(g, {split.out_link, split.neuron, old.to, old.weight, old.recurrent});
  return true;
}

bool add_link(Genome& g, InnovationHistory& history, const Settings& s, Rng& rng) {
  const bool recurrent = rng.chance(s.shared.recurrent_prob());
  // loop_each_try: NEAT 1.2.1 draws "self-loop" at each try, MultiNEAT once.
  const bool loop_each_try = recurrent && s.shared.loop_each_try();
  const bool loop = recurrent && !loop_each_try && rng.chance(s.shared.recurrent_loop_prob());
  const auto n = static_cast<std::uint32_t>(g.neurons.size());
  const std::uint32_t sources = g.inputs + 1;  // positions 0 .. inputs are inputs and the bias
  const std::uint32_t first_computed = g.inputs + 1;
  const std::uint32_t fixed = g.fixed_count();
  const std::uint32_t computed = n - first_computed;  // outputs and hidden
  Topology topology(g);

  std::uint32_t from = 0;
  std::uint32_t to = 0;
  bool found = false;
  if (loop) {
    std::vector<std::uint32_t> candidates;
    for (std::uint32_t i = first_computed; i < n; ++i) {
      if (!topology.linked(i, i))
        candidates.push_back(i);
    }
    if (!candidates.empty()) {
      from = to = candidates[rng.below(candidates.size())];
      found = true;
    }
  } else {
    const std::uint32_t hidden = n - fixed;
    for (int attempt = 0; attempt < s.shared.link_tries() && !found; ++attempt) {
      if (loop_each_try && rng.chance(s.shared.recurrent_loop_prob())) {
        from = to = first_computed + static_cast<std::uint32_t>(rng.below(computed));
        found = !topology.linked(from, to);
      } else if (recurrent) {
        from = first_computed + static_cast<std::uint32_t>(rng.below(computed));
        to = first_computed + static_cast<std::uint32_t>(rng.below(computed));
        found = from != to && !topology.linked(from, to) &&
                (from < fixed || topology.reaches(to, from));
      } else {
        const auto pick = static_cast<std::uint32_t>(rng.below(sources + hidden));
        from = pick < sources ? pick : fixed + (pick - sources);
        to = first_computed + static_cast<std::uint32_t>(rng.below(computed));
        found = from != to && !topology.linked(from, to) && !topology.reaches(to, from);
      }
    }
  }
  if (!found)
    return false;
  double weight = 0.0;
  if (s.stanley_rules()) {
    weight = rng.uniform(-1.0, 1.0);
  } else {
    weight = triangular(rng, s.multineat.weight_replacement_max_power());
  }
  const std::uint32_t from_id = g.neurons[from].id;
  const std::uint32_t to_id = g.neurons[to].id;
  insert_link(g, {history.link(from_id, to_id), from_id, to_id,
                  clamp_weight(weight, s.shared.max_weight()), recurrent});
  return true;
}

bool remove_link(Genome& g, const Settings& s, Rng& rng) {
  if (g.links.size() < 2)
    return false;
  const std::size_t n = g.neurons.size();
  std::vector<std::uint32_t> in_degree(n, 0);
  std::vector<std::uint32_t> out_degree(n, 0);
  std::vector<std::uint32_t> from;
  std::vector<std::uint32_t> to;
  g.link_positions(from, to);
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    if (from[k] != to[k]) {
      ++out_degree[from[k]];
      ++in_degree[to[k]];
    }
  }
  const std::uint32_t fixed = g.fixed_count();
  for (int attempt = 0; attempt < s.shared.link_tries(); ++attempt) {
    const std::size_t k = rng.below(g.links.size());
    const bool keeps_from = from[k] == to[k] || from[k] < fixed || out_degree[from[k]] >= 2;
    const bool keeps_to = from[k] == to[k] || to[k] < fixed || in_degree[to[k]] >= 2;
    if (keeps_from && keeps_to) {
      g.links.erase(g.links.begin() + static_cast<std::ptrdiff_t>(k));
      return true;
    }
  }
  return false;
}

bool toggle_enable(Genome& g, Rng& rng) {
  if (g.links.empty())
    return false;
  LinkGene& l = g.links[rng.below(g.links.size())];
  if (!l.enabled) {
    l.enabled = true;
    return true;
  }
  const bool other_out = std::any_of(g.links.begin(), g.links.end(), [&](const LinkGene& o) {
    return o.enabled && o.from == l.from && o.innovation != l.innovation;
  });
  if (other_out)
    l.enabled = false;
  return other_out;
}

bool reenable_link(Genome& g) {
  const auto it =
      std::find_if(g.links.begin(), g.links.end(), [](const LinkGene& l) { return !l.enabled; });
  if (it == g.links.end())
    return false;
  it->enabled = true;
  return true;
}

Mutation mutate(Genome& g, InnovationHistory& history, const Settings& s, Rng& rng) {
  if (s.stanley_rules()) {
    const auto& st = s.stanley;
    if (rng.chance(st.mutate_add_node_prob()))
      return add_neuron(g, history, s, rng) ? Mutation::kAddNeuron : Mutation::kNone;
    if (rng.chance(st.mutate_add_link_prob()))
      return add_link(g, history, s, rng) ? Mutation::kAddLink : Mutation::kNone;
    // NEAT 1.2.1's other non-structural mutations, each independent. A
    // probability of 0 draws nothing, so configs without them keep their
    // random streams.
    const bool weights = rng.chance(st.mutate_link_weights_prob());
    if (weights)
      mutate_weights_stanley(g, s, rng);
    bool enables = false;
    if (st.mutate_toggle_enable_prob() > 0.0 && rng.chance(st.mutate_toggle_enable_prob()))
      enables = toggle_enable(g, rng);
    if (st.mutate_gene_reenable_prob() > 0.0 && rng.chance(st.mutate_gene_reenable_prob()))
      enables = reenable_link(g) || enables;
    return weights ? Mutation::kWeights : enables ? Mutation::kEnable : Mutation::kNone;
  }
  const auto& m = s.multineat;
  const double weights[4] = {m.add_neuron_prob(), m.add_link_prob(), m.remove_link_prob(),
                             m.mutate_weights_prob()};
  const double total = weights[0] + weights[1] + weights[2] + weights[3];
  for (int draw = 0; draw < 64; ++draw) {
    double u = rng.uniform() * total;
    int pick = 0;
    while (pick < 3 && (u >= weights[pick] || weights[pick] == 0.0)) {
      u -= weights[pick];
      ++pick;
    }
    while (weights[pick] == 0.0)  // only after rounding at the wheel's end
      --pick;
    switch (pick) {
      case 0:
        if (add_neuron(g, history, s, rng))
          return Mutation::kAddNeuron;
        break;
      case 1:
        if (add_link(g, history, s, rng))
          return Mutation::kAddLink;
        break;
      case 2:
        if (remove_link(g, s, rng))
          return Mutation::kRemoveLink;
        break;
      default:
        if (mutate_weights_multineat(g, s, rng))
          return Mutation::kWeights;
        break;
    }
  }
  return Mutation::kNone;
}

}  // namespace sinew::neat
