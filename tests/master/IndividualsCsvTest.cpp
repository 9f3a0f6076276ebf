// individuals.csv (record_individuals): one row per evaluated individual in
// generation and individual order, full-precision numbers, empty cells for
// missing metrics, and a resumed run that ends byte-identical.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sinew/common/Error.hpp"
#include "sinew/common/Results.hpp"
#include "sinew/master/run/RunRecorder.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;
using test::read_file;
using test::scratch_dir;

struct Generation {
  std::vector<v1::Genome> genomes;
  std::vector<v1::Result> results;
};

// Generation g: three individuals with two genes, i / 3 and g + 0.1; the
// second lacks water_distance, the third is unstable.
Generation generation(std::uint32_t g) {
  Generation out;
  for (int i = 0; i < 3; ++i) {
    v1::Genome genome;
    genome.add_genes(i / 3.0);
    genome.add_genes(g + 0.1);
    out.genomes.push_back(genome);
    v1::Result r;
    r.set_outcome(i == 2 ? v1::OUTCOME_UNSTABLE : v1::OUTCOME_OK);
    r.set_fitness(i == 2 ? 0.0 : 1.0 / (g + i + 3.0));
    add_metric(r, "land_distance", 0.25 * i);
    if (i != 1)
      add_metric(r, "water_distance", 1e-7 * (g + 1));
    out.results.push_back(r);
  }
  return out;
}

void write(RunRecorder& recorder, std::uint32_t g) {
  const Generation gen = generation(g);
  std::vector<const v1::Genome*> genomes;
  for (const auto& x : gen.genomes)
    genomes.push_back(&x);
  recorder.individuals(g, genomes, gen.results);
}

const std::vector<std::string> kGenes{"fin_height", "fin_width"};
const std::vector<std::string> kMetrics{"land_distance", "water_distance"};

TEST(IndividualsCsv, OneRowPerIndividualInOrder) {
  const fs::path dir = scratch_dir("individuals-rows");
  {
    RunRecorder recorder(dir, false, std::nullopt);
    recorder.open_individuals(kGenes, kMetrics);
    write(recorder, 0);
    write(recorder, 1);
  }
  EXPECT_EQ(read_file(dir / "individuals.csv"),
            "generation,individual,outcome,fitness,fin_height,fin_width,land_distance,"
            "water_distance\n"
            "0,0,ok,0.3333333333333333,0,0.1,0,1e-07\n"
            "0,1,ok,0.25,0.3333333333333333,0.1,0.25,\n"
            "0,2,unstable,0,0.6666666666666666,0.1,0.5,1e-07\n"
            "1,0,ok,0.25,0,1.1,0,2e-07\n"
            "1,1,ok,0.2,0.3333333333333333,1.1,0.25,\n"
            "1,2,unstable,0,0.6666666666666666,1.1,0.5,2e-07\n");
}

TEST(IndividualsCsv, ResumedRunEndsByteIdentical) {
  const fs::path whole = scratch_dir("individuals-whole");
  {
    RunRecorder recorder(whole, false, std::nullopt);
    recorder.open_individuals(kGenes, kMetrics);
    for (std::uint32_t g = 0; g < 5; ++g)
      write(recorder, g);
  }
  const fs::path resumed = scratch_dir("individuals-resumed");
  {
    RunRecorder recorder(resumed, false, std::nullopt);
    recorder.open_individuals(kGenes, kMetrics);
    for (std::uint32_t g = 0; g < 4; ++g)  // generations 2 and 3 were past the checkpoint
      write(recorder, g);
  }
  {
    // And the crash cut the last row short.
    std::ofstream out(resumed / "individuals.csv", std::ios::binary | std::ios::app);
    out << "4,0,ok,0.14";
  }
  {
    RunRecorder recorder(resumed, false, 2u);  // the checkpoint was after generation 1
    recorder.open_individuals(kGenes, kMetrics);
    const std::string kept = read_file(resumed / "individuals.csv");
    EXPECT_EQ(std::count(kept.begin(), kept.end(), '\n'), 1 + 2 * 3);
    EXPECT_EQ(kept.back(), '\n');
    for (std::uint32_t g = 2; g < 5; ++g)
      write(recorder, g);
  }
  EXPECT_EQ(read_file(resumed / "individuals.csv"), read_file(whole / "individuals.csv"));
}

TEST(IndividualsCsv, ResumingWithoutTheFileOrWithAnotherHeaderFails) {
  const fs::path dir = scratch_dir("individuals-missing");
  fs::create_directories(dir);
  RunRecorder recorder(dir, false, std::nullopt);
  RunRecorder resumed(dir, false, 1u);
  EXPECT_THROW(resumed.open_individuals(kGenes, kMetrics), Error);
  {
    RunRecorder fresh(dir, false, std::nullopt);
    fresh.open_individuals(kGenes, kMetrics);
  }
  RunRecorder other(dir, false, 1u);
  EXPECT_THROW(other.open_individuals({"gene_0"}, kMetrics), Error);
}

}  // namespace
}  // namespace sinew::master
