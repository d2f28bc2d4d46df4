// The shape step after the threshold: which blobs it keeps, the band it derives from the training
// masks, when the search keeps it, its genome form (version 3) and its bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "cgpip/committee.hpp"
#include "cgpip/evaluate.hpp"

namespace {

// A 100x100 mask with blobs of 4, 100 and 2500 pixels, and two pixels that touch at a corner
// (one 8-connected blob of 2).
cv::Mat three_blobs() {
  cv::Mat m = cv::Mat::zeros(100, 100, CV_8U);
  m(cv::Rect(0, 0, 2, 2)).setTo(255);
  m(cv::Rect(10, 10, 10, 10)).setTo(255);
  m(cv::Rect(40, 40, 50, 50)).setTo(255);
  m.at<unsigned char>(95, 5) = 255;
  m.at<unsigned char>(96, 6) = 255;
  return m;
}

TEST(Shape, KeepsTheBlobsInsideTheBandOnly) {
  const cv::Mat m = three_blobs();
  const cv::Mat middle = cgpip::keep_blobs(m, {.min_share = 0.005, .max_share = 0.05});
  EXPECT_EQ(cv::countNonZero(middle), 100);
  EXPECT_EQ(middle.at<unsigned char>(15, 15), 255);
  // The bounds are inclusive: a band of exactly 4 pixels keeps the 4-pixel blob.
  EXPECT_EQ(cv::countNonZero(cgpip::keep_blobs(m, {.min_share = 4e-4, .max_share = 4e-4})), 4);
  // Diagonal neighbours are one blob of 2.
  EXPECT_EQ(cv::countNonZero(cgpip::keep_blobs(m, {.min_share = 2e-4, .max_share = 2e-4})), 2);
  EXPECT_EQ(cv::countNonZero(cgpip::keep_blobs(m, {.min_share = 0.0, .max_share = 1.0})),
            cv::countNonZero(m));
  EXPECT_EQ(cv::countNonZero(cgpip::keep_blobs(cv::Mat::zeros(7, 9, CV_8U), {})), 0);
  const cv::Mat out = cgpip::keep_blobs(m, {});
  EXPECT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(out.size(), m.size());
}

TEST(Shape, TheBandWidensTheTrainingObjectsSizes) {
  const cgpip::ShapeStep band = cgpip::shape_band({0.04, 0.01});
  EXPECT_DOUBLE_EQ(band.min_share, 0.01 / (cgpip::kShapeGrowth * cgpip::kShapeGrowth));
  EXPECT_DOUBLE_EQ(band.max_share, 0.04 * cgpip::kShapeGrowth);
  EXPECT_DOUBLE_EQ(cgpip::shape_band({0.7}).max_share, 1.0);
  EXPECT_THROW(cgpip::shape_band({}), cgpip::InputError);
}

// Object where grey > 127: one NOP node reading the grey channel.
cgpip::LoadedGenome brightness_filter() {
  cgpip::LoadedGenome g;
  cgpip::NodeGenes nop;
  nop.function = cgpip::function_index("NOP");
  nop.in0 = 0;
  g.genome.nodes = {nop};
  g.genome.output = 0;
  g.genome.threshold = 127.0f;
  g.mcc = 0.5;
  return g;
}

// A dark 200x200 frame with a bright 20x20 object and, when `distractor`, a bright 120x120 region
// labelled background: a filter by brightness finds both, the shape step only the object.
cgpip::LabelledImage scene(bool distractor, int x) {
  cgpip::LabelledImage li;
  li.image = cv::Mat(200, 200, CV_8UC3, cv::Scalar::all(20));
  li.mask = cv::Mat::zeros(200, 200, CV_8U);
  li.image(cv::Rect(x, 10, 20, 20)).setTo(cv::Scalar::all(230));
  li.mask(cv::Rect(x, 10, 20, 20)).setTo(255);
  if (distractor) li.image(cv::Rect(60, 60, 120, 120)).setTo(cv::Scalar::all(230));
  return li;
}

TEST(Shape, TheSearchKeepsTheBandOnlyWhenItRaisesTheTrainingScore) {
  for (const cgpip::Pooling pooling : {cgpip::Pooling::kMean, cgpip::Pooling::kPooled}) {
    const cgpip::TrainingSet cluttered =
        cgpip::make_training_set({scene(true, 10), scene(true, 30)}, {}, 1, {}, pooling);
    ASSERT_EQ(cluttered.object_shares.size(), 2u);
    EXPECT_DOUBLE_EQ(cluttered.object_shares[0], 400.0 / 40000.0);
    cgpip::LoadedGenome g = brightness_filter();
    ASSERT_TRUE(cgpip::choose_shape(g, cluttered));
    ASSERT_TRUE(g.shape);
    EXPECT_EQ(*g.shape, cgpip::shape_band({0.01, 0.01}));
    EXPECT_DOUBLE_EQ(g.shaped_mcc, 1.0);
    EXPECT_DOUBLE_EQ(g.training_mcc(), 1.0);
    // Applied as every consumer applies it: the distractor is gone, the object stays.
    const cv::Mat mask = cgpip::apply_filter(g, scene(true, 10).image);
    EXPECT_EQ(cv::countNonZero(mask), 400);
    EXPECT_EQ(cv::countNonZero(cgpip::apply_filter(brightness_filter(), scene(true, 10).image)), 400 + 14400);

    // Nothing to gain where the filter finds the object alone.
    const cgpip::TrainingSet clean =
        cgpip::make_training_set({scene(false, 10), scene(false, 30)}, {}, 1, {}, pooling);
    cgpip::LoadedGenome plain = brightness_filter();
    EXPECT_FALSE(cgpip::choose_shape(plain, clean));
    EXPECT_FALSE(plain.shape);
  }
}

TEST(Shape, ACommitteeEvolutionAddsTheBandOnlyInAutoMode) {
  const cgpip::TrainingSet set =
      cgpip::make_training_set({scene(true, 10), scene(true, 30)}, {}, 1, {}, cgpip::Pooling::kMean);
  cgpip::EvolveConfig config;
  config.max_evals = 50;
  config.time_budget = 0;
  config.threads = 1;
  config.seed = 3;
  cgpip::CommitteeEvolution off(set, config, {});
  off.run(nullptr);
  EXPECT_FALSE(off.result(0).shape);
  cgpip::CommitteeEvolution automatic(set, config, {.shape = cgpip::ShapeMode::kAuto});
  automatic.run(nullptr);
  cgpip::LoadedGenome expected = off.result(0);
  const bool chosen = cgpip::choose_shape(expected, set);
  const cgpip::LoadedGenome got = automatic.result(0);
  EXPECT_EQ(got.genome, expected.genome);  // the search itself is the same
  EXPECT_EQ(got.shape.has_value(), chosen);
  EXPECT_EQ(got.shape, expected.shape);
}

nlohmann::json document_of(const cgpip::LoadedGenome& g) {
  nlohmann::json doc = cgpip::genome_to_json(g.genome, {.mcc = g.mcc});
  cgpip::add_committee_json(doc, g);
  cgpip::add_shape_json(doc, g);
  return doc;
}

TEST(Shape, GenomeVersionThreeCarriesTheBandAndReadsBack) {
  cgpip::LoadedGenome g = brightness_filter();
  EXPECT_EQ(document_of(g)["version"], 1);
  EXPECT_FALSE(document_of(g).contains("shape"));
  g.shape = cgpip::ShapeStep{.min_share = 1.0 / 3.0, .max_share = 0.7};
  g.shaped_mcc = 0.8;
  const nlohmann::json doc = document_of(g);
  EXPECT_EQ(doc["version"], 3);
  const cgpip::LoadedGenome back = cgpip::genome_from_json(nlohmann::json::parse(doc.dump()), "g.json");
  ASSERT_TRUE(back.shape);
  EXPECT_EQ(*back.shape, *g.shape);  // bit for bit through the text
  EXPECT_DOUBLE_EQ(back.shaped_mcc, 0.8);
  // A committee with a shape step is version 3 too.
  g.committee.push_back({brightness_filter().genome, 0.4});
  g.votes = 1;
  const cgpip::LoadedGenome both = cgpip::genome_from_json(document_of(g), "g.json");
  EXPECT_EQ(both.members(), 2);
  EXPECT_EQ(both.shape, g.shape);
}

TEST(Shape, BadShapeStepsAreRejectedWithTheFieldNamed) {
  cgpip::LoadedGenome g = brightness_filter();
  g.shape = cgpip::ShapeStep{.min_share = 0.01, .max_share = 0.5};
  const nlohmann::json good = document_of(g);
  const auto expect_error = [](const nlohmann::json& doc, const std::string& fragment) {
    try {
      cgpip::genome_from_json(doc, "g.json");
      ADD_FAILURE() << "accepted: " << doc.dump();
    } catch (const cgpip::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("g.json"), std::string::npos) << e.what();
    }
  };
  nlohmann::json bad = good;
  bad["shape"]["min_share"] = 0.6;  // above max_share
  expect_error(bad, "max_share");
  bad = good;
  bad["shape"]["max_share"] = 1.5;
  expect_error(bad, "max_share");
  bad = good;
  bad["shape"]["min_share"] = "small";
  expect_error(bad, "min_share");
  bad = good;
  bad["shape"].erase("max_share");
  expect_error(bad, "max_share");
  bad = good;
  bad["version"] = 1;
  expect_error(bad, "a shape step needs genome version 3");
  bad = good;
  bad.erase("shape");
  expect_error(bad, "shape");
  bad = good;
  bad["version"] = 4;
  expect_error(bad, "version");
  EXPECT_THROW(cgpip::shape_mode_from_string("blobs", "--shape"), cgpip::InputError);
  EXPECT_EQ(cgpip::shape_mode_from_string("off", "--shape"), cgpip::ShapeMode::kOff);
  EXPECT_THROW(cgpip::validate(cgpip::ShapeStep{.min_share = 0.5, .max_share = 0.1}, "x"), cgpip::InputError);
}

}  // namespace
