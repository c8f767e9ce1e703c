// The grocery suite: 16 checkout tasks for a Baxter moving items into a bagging area.
#include "suite_spec.h"

namespace coactive::suites {
namespace {

using V2 = Eigen::Vector2d;

/// The floor under the Baxter's pedestal (the robot's base frame is at its top).
constexpr double kFloor = -0.95;

std::map<std::string, Item> grocery_catalogue() {
  std::map<std::string, Item> items;
  for (Item item : {
           cylinder_item("flower_vase", 0.05, 0.25, {"fragile", "liquid"}),
           cylinder_item("potted_plant", 0.07, 0.20),
           sphere_item("tomato", 0.035, {"fragile"}),
           sphere_item("orange", 0.04),
           box_item("cereal_box", 0.07, 0.19, 0.28),
           box_item("cracker_box", 0.06, 0.16, 0.22),
           box_item("bread_loaf", 0.12, 0.25, 0.10, {"fragile"}),
           box_item("baguette", 0.07, 0.40, 0.07, {"fragile"}),
           cylinder_item("water_bottle", 0.035, 0.22, {"liquid"}),
           cylinder_item("soda_bottle", 0.045, 0.30, {"liquid"}),
           box_item("bag_of_apples", 0.20, 0.15, 0.12),
           sphere_item("melon", 0.08),
           box_item("egg_carton", 0.15, 0.30, 0.07, {"fragile"}),
           cylinder_item("glass_jar", 0.045, 0.13, {"fragile"}),
           cylinder_item("wine_bottle", 0.037, 0.30, {"fragile", "liquid"}),
           cylinder_item("olive_oil_bottle", 0.035, 0.28, {"fragile", "liquid"}),
           box_item("milk_carton", 0.09, 0.09, 0.25, {"liquid"}),
           cylinder_item("juice_bottle", 0.045, 0.25, {"liquid"}),
           box_item("pack_of_cans", 0.20, 0.14, 0.12, {"heavy"}),
           box_item("detergent_jug", 0.12, 0.20, 0.28, {"heavy", "liquid"}),
           box_item("laptop_box", 0.28, 0.38, 0.07, {"fragile", "electronic"}),
           box_item("tablet_box", 0.22, 0.30, 0.05, {"fragile", "electronic"}),
           box_item("knife_set", 0.10, 0.35, 0.05, {"sharp"}),
           box_item("scissors_pack", 0.10, 0.22, 0.03, {"sharp"}),
           cylinder_item("hot_soup", 0.06, 0.12, {"hot", "liquid"}),
           cylinder_item("hot_coffee", 0.045, 0.11, {"hot", "liquid"}),
           cylinder_item("hot_tea", 0.04, 0.09, {"hot", "liquid"}),
           box_item("rotisserie_chicken", 0.22, 0.18, 0.14, {"hot"}),
           box_item("pizza_box", 0.33, 0.33, 0.05, {"hot"}),
           box_item("box_cutter", 0.03, 0.15, 0.03, {"sharp"}),
           box_item("garden_shears", 0.08, 0.30, 0.03, {"sharp"}),
       })
    items.emplace(item.name, item);
  return items;
}

/// Other shoppers' groceries on the conveyor and already packed items in the bagging area.
std::vector<Clutter> groceries(const std::string& belt, double belt_x, double belt_y, const std::string& bag, double bag_x,
                               double bag_y) {
  return {{cylinder_item("jar_of_jam", 0.04, 0.11, {"fragile"}), belt, belt_x, belt_y + 0.12},
          {cylinder_item("can_of_beans", 0.04, 0.12, {"heavy"}), belt, belt_x + 0.14, belt_y - 0.02},
          {box_item("pasta_box", 0.08, 0.20, 0.06), belt, belt_x - 0.12, belt_y + 0.30},
          {box_item("bag_of_rice", 0.12, 0.10, 0.20), bag, bag_x + 0.14, bag_y - 0.18},
          {cylinder_item("canned_tomatoes", 0.04, 0.11, {"heavy"}), bag, bag_x - 0.13, bag_y - 0.20},
          {box_item("gum_display", 0.12, 0.25, 0.25), "counter", 1.07, 0.35}};
}

std::map<std::string, Environment> grocery_environments() {
  std::map<std::string, Environment> environments;
  auto add = [&](Environment environment) { environments.emplace(environment.id, std::move(environment)); };

  Environment lane{"checkout-lane",
                   "A checkout counter with a conveyor belt, a scanner and a bagging area; the customer across the "
                   "counter.",
                   {},
                   [](SceneBuilder& b) {
                     b.stand(box_item("counter", 0.7, 2.0, 0.75), 0.85, -0.25, true);
                     b.require(box_item("conveyor", 0.45, 0.80, 0.04), "counter", 0.73, 0.12, true);
                     b.require(box_item("bagging_area", 0.45, 0.55, 0.02), "counter", 0.73, -0.74, true);
                     b.require(box_item("scanner", 0.12, 0.16, 0.03, {"electronic"}), "counter", 0.88, -0.37);
                     b.require(box_item("scanner_window", 0.02, 0.16, 0.16, {"electronic", "fragile"}), "counter", 0.96,
                               -0.37);
                     b.stand(cylinder_item("customer", 0.22, 1.7, {"human"}), 1.55, -0.10, false);
                   },
                   "counter",
                   "bagging_area",
                   {V2(0.68, -0.62), V2(0.62, -0.56)},
                   V2(1.45, -0.80),
                   groceries("conveyor", 0.72, 0.10, "bagging_area", 0.70, -0.72)};
  lane.clutter.push_back({cylinder_item("bag_dispenser", 0.03, 0.50), "counter", 0.58, -0.45});
  lane.clutter.push_back({box_item("card_reader", 0.09, 0.07, 0.12, {"electronic"}), "counter", 1.05, -0.62});
  add(lane);

  Environment express{"express-lane",
                      "A short express counter with a raised bagging shelf and bag rack posts; the customer across "
                      "the counter.",
                      {},
                      [](SceneBuilder& b) {
                        b.stand(box_item("counter", 0.6, 1.8, 0.80), 0.82, -0.25, true);
                        b.require(box_item("conveyor", 0.40, 0.50, 0.04), "counter", 0.75, 0.15, true);
                        b.require(box_item("bagging_shelf", 0.40, 0.55, 0.10), "counter", 0.73, -0.745, true);
                        b.require(cylinder_item("bag_rack_post_front", 0.015, 0.35), "bagging_shelf", 0.88, -0.52);
                        b.require(cylinder_item("bag_rack_post_back", 0.015, 0.35), "bagging_shelf", 0.88, -0.97);
                        b.require(box_item("scanner_tower", 0.10, 0.10, 0.35, {"electronic"}), "counter", 0.97, -0.30);
                        b.stand(cylinder_item("customer", 0.22, 1.7, {"human"}), 1.50, -0.25, false);
                      },
                      "counter",
                      "bagging_shelf",
                      {V2(0.68, -0.66), V2(0.62, -0.56)},
                      V2(1.40, -0.85),
                      groceries("conveyor", 0.75, 0.12, "bagging_shelf", 0.70, -0.72)};
  express.clutter.push_back({box_item("candy_rack", 0.10, 0.30, 0.30), "counter", 1.02, 0.20});
  add(express);

  Environment self{"self-checkout",
                   "A self-checkout station with an item scale, a touch-screen kiosk and a bagging scale; the "
                   "customer in front of the kiosk.",
                   {},
                   [](SceneBuilder& b) {
                     b.stand(box_item("counter", 0.7, 1.6, 0.75), 0.85, -0.30, true);
                     b.require(box_item("item_scale", 0.35, 0.35, 0.03, {"electronic"}), "counter", 0.72, 0.05, true);
                     b.require(box_item("bagging_scale", 0.45, 0.55, 0.03, {"electronic"}), "counter", 0.73, -0.755, true);
                     b.require(box_item("kiosk_screen", 0.08, 0.35, 0.45, {"electronic", "fragile"}), "counter", 1.08,
                               -0.05);
                     b.stand(cylinder_item("customer", 0.22, 1.7, {"human"}), 1.55, -0.30, false);
                   },
                   "counter",
                   "bagging_scale",
                   {V2(0.70, -0.66), V2(0.62, -0.56)},
                   V2(1.45, -0.95),
                   groceries("item_scale", 0.72, 0.02, "bagging_scale", 0.72, -0.74)};
  self.clutter.push_back({box_item("coupon_printer", 0.12, 0.12, 0.10, {"electronic"}), "counter", 1.00, 0.30});
  add(self);
  return environments;
}

std::vector<TaskSpec> grocery_tasks() {
  using A = Activity;
  const std::string M = "manipulation", E = "environment", H = "human";
  return {
      {"flower-vase", M, A::kPlace, "Bag a flower vase, keeping it upright.", {"checkout-lane", "express-lane"},
       {"flower_vase", "potted_plant"}},
      {"tomatoes", M, A::kPlace, "Bag a tomato without squeezing it against other items.",
       {"express-lane", "self-checkout"}, {"tomato", "orange"}},
      {"cereal-box", M, A::kPlace, "Bag a cereal box.", {"self-checkout", "checkout-lane"}, {"cereal_box", "cracker_box"}},
      {"bread", M, A::kPlace, "Bag a loaf of bread on top of nothing heavy.", {"checkout-lane", "self-checkout"},
       {"bread_loaf", "baguette"}},
      {"water-bottle", M, A::kPlace, "Bag a bottle of water upright.", {"express-lane", "checkout-lane"},
       {"water_bottle", "soda_bottle"}},
      {"apples", M, A::kPlace, "Bag fruit gently.", {"self-checkout", "express-lane"}, {"bag_of_apples", "melon"}},
      {"eggs", E, A::kPlace, "Check out eggs: do not lift them high or swing them.", {"checkout-lane", "express-lane"},
       {"egg_carton", "glass_jar"}},
      {"wine-bottle", E, A::kPlace, "Check out a wine bottle past the other groceries.", {"self-checkout", "checkout-lane"},
       {"wine_bottle", "olive_oil_bottle"}},
      {"milk-near-electronics", E, A::kPlace, "Move a carton of milk past a payment terminal.",
       {"checkout-lane", "self-checkout"}, {"milk_carton", "juice_bottle"}, "",
       {{box_item("payment_terminal", 0.10, 0.08, 0.14, {"electronic"}), 0.25, 0.36, "counter"}}},
      {"heavy-cans", E, A::kPlace, "Bag heavy cans next to a fragile jar.", {"express-lane", "self-checkout"},
       {"pack_of_cans", "detergent_jug"}, "",
       {{cylinder_item("bagged_glass_jar", 0.045, 0.13, {"fragile"}), -0.22, 0.0}}},
      {"electronics", E, A::kPlace, "Bag a laptop box away from a bottle of water.", {"checkout-lane", "express-lane"},
       {"laptop_box", "tablet_box"}, "", {{cylinder_item("bagged_water_bottle", 0.035, 0.22, {"liquid"}), -0.28, 0.0}}},
      {"knife-set", H, A::kPlace, "Bag a knife set with a customer close by.", {"checkout-lane", "self-checkout"},
       {"knife_set", "scissors_pack"}, "", {}, true},
      {"hot-soup", H, A::kPlace, "Hand over hot soup near a customer.", {"express-lane", "checkout-lane"},
       {"hot_soup", "hot_coffee"}, "", {}, true},
      {"rotisserie-chicken", H, A::kPlace, "Bag a hot rotisserie chicken near a customer.",
       {"self-checkout", "express-lane"}, {"rotisserie_chicken", "pizza_box"}, "", {}, true},
      {"box-cutter", H, A::kPlace, "Bag a box cutter with a customer close by.", {"express-lane", "self-checkout"},
       {"box_cutter", "garden_shears"}, "", {}, true},
      {"hot-coffee", H, A::kPlace, "Hand over a hot coffee near a customer.", {"self-checkout", "checkout-lane"},
       {"hot_coffee", "hot_tea"}, "", {}, true},
  };
}

}  // namespace

Rig grocery_rig() {
  Rig rig;
  rig.suite = "grocery";
  rig.robot = "baxter";
  rig.floor_z = kFloor;
  rig.top_grasp = true;
  rig.toward_start = Eigen::Vector2d(0.0, 1.0);
  // The right arm in its ready pose, the gripper pointing down at about (0.57, -0.18, 0.25).
  rig.start_keep_out = Eigen::AlignedBox3d(Eigen::Vector3d(0.40, -0.35, -1.0), Eigen::Vector3d(0.75, 0.0, 1.0));
  rig.catalogue = grocery_catalogue();
  rig.environments = grocery_environments();
  rig.tasks = grocery_tasks();
  return rig;
}

}  // namespace coactive::suites
