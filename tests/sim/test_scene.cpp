// The kitchen and factory scenes: seeded layouts within their ranges, bodies that rest, frames that are the
// same for the same seed and differ for another, an id buffer that shows every object, and projections that
// land on the objects' pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>

#include <btBulletDynamicsCommon.h>
#include <opencv2/imgproc.hpp>

#include "sim/physics/arm.h"
#include "sim/render/renderer.h"
#include "sim/scene/scene.h"
#include "sim/scene/scene_view.h"

namespace h2rat::sim::scene {
namespace {

const Scenario kScenarios[] = {Scenario::kitchen, Scenario::factory};

double reach_of(const SceneLayout& L, const Eigen::Vector3d& p) {
  return (p - L.arm_base.translation()).head<2>().norm();
}

TEST(SceneLayout, KitchenHasItsObjectsAndPlacesWithinReach) {
  for (std::uint32_t seed = 0; seed < 40; ++seed) {
    const SceneLayout L = make_kitchen(seed);
    for (const char* name : {"table", "water_cup", "empty_cup", "bottle", "plate", "person", "chair", "sink_counter",
                             "walls", "floor", "carpet"}) {
      EXPECT_TRUE(L.has_object(name)) << name << " seed " << seed;
    }
    for (const char* name : {"water_cup", "empty_cup", "bottle", "plate"}) {
      const double r = reach_of(L, L.object(name).pose.translation());
      EXPECT_GT(r, 0.3) << name << " seed " << seed;
      EXPECT_LT(r, 0.6) << name << " seed " << seed;
    }
    const Place& target = L.place("cup_target");
    const Place& reach = L.place("person_reach");
    EXPECT_LT(reach_of(L, target.position), 0.6);
    EXPECT_LT((target.position - reach.position).head<2>().norm(), reach.radius) << "person cannot reach the target";
    EXPECT_GT((L.place("water_cup_start").position - reach.position).head<2>().norm(), reach.radius)
        << "the cup must start out of the person's reach, or there is nothing to do";
    // Right of the plate as the person (facing -x) sees it is +y; clear of the plate's rim.
    EXPECT_GT(target.position.y(), L.place("plate").position.y() + L.place("plate").radius);
    EXPECT_NO_THROW(L.place("sink"));
    EXPECT_NO_THROW(L.place("person_head"));
  }
}

TEST(SceneLayout, FactoryHasThreeToSixGearsExactlyOneDefective) {
  std::set<int> counts_seen;
  for (std::uint32_t seed = 0; seed < 60; ++seed) {
    const SceneLayout L = make_factory(seed);
    int gears = 0, defective = 0;
    for (const SceneObject& o : L.objects) {
      if (o.name.rfind("gear_", 0) != 0) continue;
      ++gears;
      const bool bad = o.name == "gear_defective";
      defective += bad;
      const std::string& mesh = o.visuals.at(0).shape.mesh_path;
      EXPECT_EQ(mesh.find("_missing") != std::string::npos, bad) << o.name << " shows " << mesh;
      const double r = reach_of(L, o.pose.translation());
      EXPECT_GT(r, 0.3) << o.name << " seed " << seed;
      EXPECT_LT(r, 0.6) << o.name << " seed " << seed;
    }
    EXPECT_GE(gears, 3) << "seed " << seed;
    EXPECT_LE(gears, 6) << "seed " << seed;
    EXPECT_EQ(defective, 1) << "seed " << seed;
    counts_seen.insert(gears);
    for (const char* name : {"red_bin", "green_bin", "conveyor", "workbench"}) EXPECT_TRUE(L.has_object(name)) << name;
    for (const char* name : {"red_bin", "green_bin", "defective_gear_start", "bench_empty", "conveyor"}) {
      EXPECT_NO_THROW(L.place(name)) << name;
    }
    EXPECT_LT(reach_of(L, L.place("red_bin").position), 0.6);
    EXPECT_GT(reach_of(L, L.place("red_bin").position), 0.3);
  }
  EXPECT_GE(counts_seen.size(), 3u) << "the gear count hardly varies with the seed";
}

// Movable objects stand apart: no two collision cylinders overlap at the start (with 1 cm to spare).
TEST(SceneLayout, MovableObjectsDoNotOverlap) {
  for (Scenario s : kScenarios) {
    for (std::uint32_t seed = 0; seed < 60; ++seed) {
      const SceneLayout L = make_scene(s, seed);
      std::vector<const SceneObject*> movable;
      for (const SceneObject& o : L.objects) {
        if (o.mass > 0) movable.push_back(&o);
      }
      for (size_t i = 0; i < movable.size(); ++i) {
        for (size_t j = i + 1; j < movable.size(); ++j) {
          const double d = (movable[i]->pose.translation() - movable[j]->pose.translation()).head<2>().norm();
          const double r = movable[i]->collision[0].size.x() + movable[j]->collision[0].size.x();
          EXPECT_GT(d, r + 0.01) << scenario_name(s) << " seed " << seed << ": " << movable[i]->name << " and "
                                 << movable[j]->name;
        }
      }
    }
  }
}

TEST(SceneLayout, SameSeedSameLayoutOtherSeedOtherLayout) {
  for (Scenario s : kScenarios) {
    const SceneLayout a = make_scene(s, 11), b = make_scene(s, 11), c = make_scene(s, 12);
    ASSERT_EQ(a.objects.size(), b.objects.size());
    bool any_difference = a.objects.size() != c.objects.size();
    for (size_t i = 0; i < a.objects.size(); ++i) {
      EXPECT_TRUE(a.objects[i].pose.isApprox(b.objects[i].pose, 0.0)) << a.objects[i].name;
      if (i < c.objects.size() && !a.objects[i].pose.isApprox(c.objects[i].pose, 1e-9)) any_difference = true;
    }
    EXPECT_TRUE(any_difference);
    EXPECT_FALSE(a.camera.pose().isApprox(c.camera.pose(), 1e-9)) << "camera pose does not vary";
  }
  EXPECT_THROW(parse_scenario("garden"), std::invalid_argument);
  EXPECT_THROW(make_kitchen(1).object("unicorn"), std::out_of_range);
}

// Objects placed in the world rest where they were put: nothing interpenetrates or floats at the start.
TEST(SceneWorldTest, BodiesRestAtTheirStartPoses) {
  for (Scenario s : kScenarios) {
    for (std::uint32_t seed : {3u, 4u}) {
      SceneWorld w = make_scene_world(s, seed, /*with_arm=*/true);
      std::map<std::string, Eigen::Vector3d> start;
      for (const SceneObject& o : w.layout.objects) {
        if (o.mass > 0) start[o.name] = o.pose.translation();
      }
      w.world->step(1.0);
      for (const auto& [name, p] : start) {
        const btRigidBody* body = w.world->find_body(name);
        ASSERT_NE(body, nullptr) << name;
        const double moved = (pose_of(*body).translation() - p).norm();
        EXPECT_LT(moved, 0.005) << scenario_name(s) << " seed " << seed << ": " << name << " moved " << moved << " m";
      }
    }
  }
}

class SceneRender : public ::testing::Test {
 protected:
  render::OffscreenRenderer renderer;
};

TEST_F(SceneRender, SameSeedSameFrameBitForBitOtherSeedDiffers) {
  for (Scenario s : kScenarios) {
    SceneWorld a = make_scene_world(s, 21), b = make_scene_world(s, 21), c = make_scene_world(s, 22);
    render::OffscreenRenderer other_renderer;  // a second context must draw the same bits
    const RenderedView va = render_view(*a.world, a.layout, renderer, 448, 448);
    const RenderedView vb = render_view(*b.world, b.layout, other_renderer, 448, 448);
    const RenderedView vc = render_view(*c.world, c.layout, renderer, 448, 448);
    EXPECT_EQ(cv::norm(va.color, vb.color, cv::NORM_INF), 0.0) << scenario_name(s);
    EXPECT_EQ(cv::norm(va.ids, vb.ids, cv::NORM_INF), 0.0) << scenario_name(s);
    cv::Mat diff;
    cv::absdiff(va.color, vc.color, diff);
    cv::Mat grey;
    cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(grey > 8), 448 * 448 / 20) << scenario_name(s) << ": another seed, nearly the same frame";
  }
}

// Every object and the person show in the 448x448 frame (with the arm at Home) on several seeds, and the id
// buffer holds nothing but entity ids.
TEST_F(SceneRender, IdBufferShowsEveryObject) {
  for (Scenario s : kScenarios) {
    for (std::uint32_t seed : {0u, 1u, 2u, 5u, 9u}) {
      SceneWorld w = make_scene_world(s, seed);
      const RenderedView v = render_view(*w.world, w.layout, renderer, 448, 448);
      int max_id = 0;
      for (const Entity& e : w.world->entities()) max_id = std::max(max_id, e.id);
      double min_value = 0, max_value = 0;
      cv::minMaxLoc(v.ids, &min_value, &max_value);
      EXPECT_LE(max_value, max_id);
      const std::vector<long> counts = id_pixel_counts(v.ids, max_id);
      for (const Entity& e : w.world->entities()) {
        if (e.kind != EntityKind::object && e.kind != EntityKind::person) continue;
        EXPECT_GE(counts[e.id], 40) << scenario_name(s) << " seed " << seed << ": " << e.name << " has "
                                    << counts[e.id] << " pixels";
      }
      for (const char* link : {"link_2", "link_3", "link_6"}) {
        const Entity* e = w.world->find_entity(link);
        ASSERT_NE(e, nullptr) << link;
        EXPECT_GT(counts[e->id], 40) << link;
      }
    }
  }
}

// A point on each object, projected with the camera, lands on that object's pixels in the id buffer.
TEST_F(SceneRender, ProjectionLandsOnTheObjectsPixels) {
  for (Scenario s : kScenarios) {
    for (std::uint32_t seed : {1u, 7u}) {
      SceneWorld w = make_scene_world(s, seed, /*with_arm=*/false);  // nothing in front of the objects
      const RenderedView v = render_view(*w.world, w.layout, renderer, 448, 448);
      int checked = 0;
      for (const SceneObject& o : w.layout.objects) {
        if (o.kind != EntityKind::object && o.kind != EntityKind::person) continue;
        // Gears have a bore at their centre: aim at the ring between bore and teeth on the top face.
        Eigen::Vector3d point = o.pose.translation();
        if (o.name.rfind("gear_", 0) == 0) point = o.pose * Eigen::Vector3d(0.6 * o.collision[0].size.x(), 0, 0.45 * o.collision[0].size.z());
        if (o.name == "person") point = w.layout.place("person_head").position;
        const auto p = v.camera.project(point);
        ASSERT_TRUE(p && p->inside) << o.name;
        const Entity* e = w.world->find_entity(o.name);
        ASSERT_NE(e, nullptr);
        const int id = v.ids.at<unsigned short>(static_cast<int>(p->pixel.y()), static_cast<int>(p->pixel.x()));
        EXPECT_EQ(id, e->id) << scenario_name(s) << " seed " << seed << ": " << o.name << " projects to ("
                             << p->pixel.transpose() << ")";
        ++checked;
      }
      EXPECT_GE(checked, 4);
    }
  }
}

}  // namespace
}  // namespace h2rat::sim::scene
