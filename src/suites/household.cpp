// The household suite: 35 tasks for a PR2 at kitchen counters, tables, shelves and desks.
#include "suite_spec.h"

namespace coactive::suites {
namespace {

using V2 = Eigen::Vector2d;

std::map<std::string, Item> household_catalogue() {
  std::map<std::string, Item> items;
  for (Item item : {
           cylinder_item("cup", 0.04, 0.12, {"liquid"}),
           cylinder_item("mug", 0.045, 0.10, {"liquid"}),
           cylinder_item("glass_of_water", 0.035, 0.14, {"fragile", "liquid"}),
           cylinder_item("wine_glass", 0.04, 0.18, {"fragile"}),
           cylinder_item("bowl", 0.075, 0.07),
           cylinder_item("mixing_bowl", 0.09, 0.09),
           cylinder_item("bowl_of_water", 0.075, 0.07, {"liquid"}),
           cylinder_item("bowl_of_soup", 0.075, 0.07, {"hot", "liquid"}),
           cylinder_item("bottle", 0.035, 0.25, {"liquid"}),
           cylinder_item("wine_bottle", 0.037, 0.30, {"fragile", "liquid"}),
           box_item("juice_carton", 0.07, 0.07, 0.20, {"liquid"}),
           cylinder_item("pen", 0.006, 0.14),
           cylinder_item("marker", 0.009, 0.13),
           box_item("cereal_box", 0.07, 0.19, 0.28),
           box_item("cracker_box", 0.06, 0.16, 0.22),
           box_item("book", 0.16, 0.03, 0.23),
           box_item("notebook", 0.15, 0.025, 0.21),
           cylinder_item("flower_vase", 0.05, 0.25, {"fragile", "liquid"}),
           cylinder_item("glass_vase", 0.045, 0.20, {"fragile"}),
           sphere_item("tomato", 0.035, {"fragile"}),
           sphere_item("apple", 0.04),
           box_item("egg_carton", 0.15, 0.30, 0.07, {"fragile"}),
           cylinder_item("glass_jar", 0.045, 0.13, {"fragile"}),
           cylinder_item("plate_stack", 0.11, 0.06, {"fragile"}),
           cylinder_item("glass_bowl", 0.08, 0.08, {"fragile"}),
           box_item("metal_box", 0.20, 0.15, 0.12, {"heavy"}),
           cylinder_item("cast_iron_pot", 0.10, 0.12, {"heavy"}),
           box_item("metal_toolbox", 0.12, 0.25, 0.12, {"heavy"}),
           cylinder_item("paint_can", 0.085, 0.19, {"heavy", "liquid"}),
           box_item("kitchen_knife", 0.025, 0.015, 0.30, {"sharp"}),
           box_item("fork", 0.02, 0.01, 0.19, {"sharp"}),
           box_item("scissors", 0.02, 0.08, 0.18, {"sharp"}),
           box_item("letter_opener", 0.02, 0.01, 0.22, {"sharp"}),
           cylinder_item("screwdriver", 0.012, 0.22, {"sharp"}),
           cylinder_item("hot_coffee", 0.045, 0.11, {"hot", "liquid"}),
           cylinder_item("hot_tea", 0.04, 0.09, {"hot", "liquid"}),
           cylinder_item("teapot", 0.07, 0.14, {"hot", "liquid"}),
           cylinder_item("kettle", 0.08, 0.18, {"hot", "liquid"}),
           cylinder_item("coffee_pot", 0.06, 0.20, {"hot", "liquid"}),
       })
    items.emplace(item.name, item);
  return items;
}

// A data table longer than 100 lines: the seven household environments, each one entry of
// furniture, goal slots and clutter read best as one literal next to the others.
std::map<std::string, Environment> household_environments() {
  std::map<std::string, Environment> environments;
  auto add = [&](Environment environment) { environments.emplace(environment.id, std::move(environment)); };

  add({"kitchen-counter",
       "A kitchen counter with a backsplash, appliances and groceries.",
       {{"torso_lift_joint", 0.30}},
       [](SceneBuilder& b) {
         b.stand(box_item("kitchen_counter", 0.6, 1.8, 0.86), 0.80, 0.10, true);
         b.require(box_item("backsplash", 0.03, 1.8, 0.45), "kitchen_counter", 1.085, 0.10);
       },
       "kitchen_counter",
       "kitchen_counter",
       {V2(0.70, 0.18), V2(0.62, 0.32)},
       V2(0.80, 1.30),
       {{cylinder_item("olive_oil", 0.035, 0.28, {"liquid"}), "kitchen_counter", 0.66, -0.05},
        {cylinder_item("paper_towels", 0.06, 0.27), "kitchen_counter", 0.78, 0.04},
        {cylinder_item("electric_kettle", 0.08, 0.22, {"electronic"}), "kitchen_counter", 0.96, 0.05},
        {box_item("toaster", 0.16, 0.26, 0.19, {"electronic"}), "kitchen_counter", 0.97, -0.35},
        {box_item("spice_rack", 0.08, 0.25, 0.12), "kitchen_counter", 1.00, 0.40},
        {cylinder_item("fruit_basket", 0.10, 0.10), "kitchen_counter", 0.85, 0.78},
        {cylinder_item("sugar_jar", 0.05, 0.15, {"fragile"}), "kitchen_counter", 0.62, 0.64},
        {box_item("coffee_maker", 0.2, 0.18, 0.3, {"electronic"}), "kitchen_counter", 0.95, -0.62},
        {cylinder_item("blender", 0.07, 0.35, {"electronic"}), "kitchen_counter", 0.95, 0.28},
        {cylinder_item("salt_pig", 0.04, 0.08), "kitchen_counter", 0.85, -0.14},
        {cylinder_item("mug_tree", 0.06, 0.25), "kitchen_counter", 0.62, 0.48}}});

  add({"dining-table",
       "A set dining table with plates, glasses and a fruit bowl.",
       {{"torso_lift_joint", 0.20}},
       [](SceneBuilder& b) { b.stand(box_item("dining_table", 0.8, 1.4, 0.74), 0.85, 0.05, true); },
       "dining_table",
       "dining_table",
       {V2(0.70, 0.18), V2(0.62, 0.32)},
       V2(1.05, 1.00),
       {{cylinder_item("water_glass", 0.035, 0.18, {"fragile"}), "dining_table", 0.68, -0.03},
        {cylinder_item("candle", 0.03, 0.25, {"hot"}), "dining_table", 0.84, 0.08},
        {cylinder_item("dinner_plate", 0.12, 0.02, {"fragile"}), "dining_table", 1.10, 0.28},
        {cylinder_item("dinner_plate", 0.12, 0.02, {"fragile"}), "dining_table", 1.10, -0.22},
        {cylinder_item("salt_shaker", 0.02, 0.09), "dining_table", 0.95, 0.02},
        {cylinder_item("fruit_bowl", 0.11, 0.09), "dining_table", 0.95, 0.58},
        {box_item("napkin_holder", 0.06, 0.12, 0.10), "dining_table", 0.60, 0.62},
        {cylinder_item("wine_carafe", 0.05, 0.26, {"fragile", "liquid"}), "dining_table", 1.05, -0.45},
        {cylinder_item("pepper_mill", 0.025, 0.20), "dining_table", 0.76, -0.07},
        {cylinder_item("water_jug", 0.06, 0.24, {"liquid"}), "dining_table", 0.62, 0.50},
        {box_item("bread_basket", 0.20, 0.15, 0.08), "dining_table", 1.12, 0.58}}});

  add({"bookshelf",
       "A low cabinet with an open shelf on top, books and decorations.",
       {{"torso_lift_joint", 0.30}},
       [](SceneBuilder& b) {
         b.stand(box_item("cabinet", 0.5, 1.3, 0.80), 0.75, 0.15, true);
         b.require(box_item("shelf_side_right", 0.40, 0.02, 0.46), "cabinet", 0.80, -0.22, true);
         b.require(box_item("shelf_side_left", 0.40, 0.02, 0.46), "cabinet", 0.80, 0.75, true);
         b.add_at(box_item("shelf_board", 0.40, 0.99, 0.02), Eigen::Vector3d(0.80, 0.265, 0.80 + 0.46 + 0.01), true);
       },
       "cabinet",
       "cabinet",
       {V2(0.70, 0.18), V2(0.64, 0.32)},
       V2(0.80, 1.25),
       {{box_item("row_of_books", 0.20, 0.16, 0.24), "cabinet", 0.88, -0.12},
        {box_item("photo_frame", 0.03, 0.15, 0.20, {"fragile"}), "cabinet", 0.95, 0.62},
        {cylinder_item("ceramic_figure", 0.04, 0.16, {"fragile"}), "cabinet", 0.90, 0.30},
        {box_item("books_on_shelf", 0.20, 0.30, 0.24), "shelf_board", 0.85, 0.05},
        {cylinder_item("plant_pot", 0.07, 0.15), "shelf_board", 0.85, 0.45},
        {box_item("radio", 0.12, 0.20, 0.12, {"electronic"}), "shelf_board", 0.80, 0.65},
        {cylinder_item("table_lamp", 0.06, 0.40, {"electronic"}), "cabinet", 0.93, -0.40}}});

  add({"coffee-table",
       "A low coffee table in front of a sofa, with magazines and a candle.",
       {{"torso_lift_joint", 0.0}},
       [](SceneBuilder& b) {
         b.stand(box_item("coffee_table", 0.6, 1.1, 0.45), 0.75, 0.10, true);
         b.stand(box_item("sofa", 0.8, 1.8, 0.42), 1.65, 0.10, true);
       },
       "coffee_table",
       "coffee_table",
       {V2(0.66, 0.16), V2(0.60, 0.30)},
       V2(0.75, 1.00),
       {{cylinder_item("pillar_candle", 0.04, 0.20, {"hot"}), "coffee_table", 0.62, -0.02},
        {cylinder_item("decor_bowl", 0.09, 0.08, {"fragile"}), "coffee_table", 0.88, 0.05},
        {box_item("magazines", 0.22, 0.30, 0.02), "coffee_table", 0.90, -0.25},
        {box_item("tv_remote", 0.05, 0.15, 0.02, {"electronic"}), "coffee_table", 0.95, 0.50},
        {cylinder_item("potted_plant", 0.07, 0.30), "coffee_table", 0.92, 0.30},
        {box_item("tissue_box", 0.12, 0.22, 0.10), "sofa", 1.45, -0.40},
        {cylinder_item("coffee_mug", 0.045, 0.10, {"liquid"}), "coffee_table", 0.80, -0.08},
        {box_item("board_game", 0.25, 0.25, 0.06), "coffee_table", 0.92, 0.55}}});

  add({"study-desk",
       "A desk with a monitor, keyboard, lamp and books.",
       {{"torso_lift_joint", 0.20}},
       [](SceneBuilder& b) { b.stand(box_item("desk", 0.7, 1.5, 0.73), 0.85, 0.10, true); },
       "desk",
       "desk",
       {V2(0.70, 0.18), V2(0.62, 0.32)},
       V2(1.00, 1.15),
       {{box_item("monitor", 0.06, 0.50, 0.35, {"electronic"}), "desk", 1.10, 0.05},
        {box_item("keyboard", 0.15, 0.44, 0.03, {"electronic"}), "desk", 0.85, -0.02},
        {box_item("desk_organizer", 0.10, 0.15, 0.20), "desk", 0.64, 0.02},
        {cylinder_item("desk_lamp", 0.07, 0.42, {"electronic"}), "desk", 1.05, -0.45},
        {box_item("stack_of_books", 0.22, 0.16, 0.20), "desk", 1.05, 0.62},
        {box_item("speaker", 0.10, 0.10, 0.18, {"electronic"}), "desk", 0.98, -0.22},
        {box_item("phone", 0.08, 0.15, 0.01, {"electronic"}), "desk", 0.66, 0.75},
        {cylinder_item("water_bottle", 0.035, 0.22, {"liquid"}), "desk", 0.92, 0.30},
        {box_item("headphones", 0.15, 0.18, 0.06, {"electronic"}), "desk", 1.05, 0.36},
        {box_item("notepad", 0.15, 0.20, 0.01), "desk", 0.62, 0.55}}});

  add({"living-room",
       "A glass coffee table in a living room, with a glass bowl and a decanter.",
       {{"torso_lift_joint", 0.05}},
       [](SceneBuilder& b) {
         b.stand(box_item("glass_table", 0.6, 1.0, 0.50, {"fragile"}), 0.78, 0.10, true);
         b.stand(box_item("sofa", 0.8, 1.8, 0.42), 1.70, 0.10, true);
       },
       "glass_table",
       "glass_table",
       {V2(0.68, 0.16), V2(0.61, 0.30)},
       V2(0.80, 0.95),
       {{cylinder_item("decanter", 0.05, 0.25, {"fragile", "liquid"}), "glass_table", 0.64, -0.04},
        {cylinder_item("glass_bowl_decor", 0.10, 0.08, {"fragile"}), "glass_table", 0.92, -0.10},
        {box_item("magazines", 0.22, 0.30, 0.02), "glass_table", 0.95, 0.35},
        {cylinder_item("candle", 0.03, 0.15, {"hot"}), "glass_table", 0.80, 0.06},
        {box_item("game_console", 0.20, 0.25, 0.05, {"electronic"}), "sofa", 1.50, -0.45},
        {cylinder_item("vase_of_tulips", 0.05, 0.30, {"fragile", "liquid"}), "glass_table", 0.95, 0.12},
        {box_item("photo_book", 0.15, 0.22, 0.03), "glass_table", 0.62, 0.48},
        {cylinder_item("bowl_of_nuts", 0.06, 0.05), "glass_table", 0.98, 0.50}}});

  add({"patio",
       "A round glass garden table with a plant, a pitcher and glasses.",
       {{"torso_lift_joint", 0.20}},
       [](SceneBuilder& b) { b.stand(cylinder_item("patio_table", 0.45, 0.72, {"fragile"}), 0.92, 0.20, true); },
       "patio_table",
       "patio_table",
       {V2(0.70, 0.18), V2(0.64, 0.32)},
       V2(1.00, 0.95),
       {{cylinder_item("pitcher", 0.06, 0.22, {"liquid"}), "patio_table", 0.78, 0.02},
        {cylinder_item("plant_pot", 0.10, 0.25), "patio_table", 1.12, 0.05},
        {cylinder_item("iced_tea_glass", 0.035, 0.15, {"fragile", "liquid"}), "patio_table", 1.05, 0.35},
        {box_item("sunscreen", 0.04, 0.06, 0.16), "patio_table", 1.20, 0.30},
        {cylinder_item("citronella_candle", 0.05, 0.10, {"hot"}), "patio_table", 0.95, -0.12},
        {cylinder_item("watering_can", 0.07, 0.20, {"liquid"}), "patio_table", 1.15, 0.45},
        {box_item("napkins", 0.12, 0.12, 0.03), "patio_table", 0.92, 0.55},
        {cylinder_item("ice_bucket", 0.07, 0.20, {"liquid"}), "patio_table", 1.25, 0.20},
        {cylinder_item("fruit_plate", 0.09, 0.02), "patio_table", 0.98, 0.22},
        {cylinder_item("lantern", 0.05, 0.25, {"hot"}), "patio_table", 1.18, -0.04},
        {cylinder_item("candle_jar", 0.04, 0.10, {"hot"}), "patio_table", 0.72, 0.50}}});
  return environments;
}

Hazard laptop(double along, double across) { return {box_item("laptop", 0.30, 0.22, 0.025, {"electronic"}), along, across}; }
/// The laptop's screen stands on its back edge: `on` the laptop placed by laptop(along, across).
Hazard laptop_screen(double along, double across) {
  return {box_item("laptop_screen", 0.02, 0.22, 0.20, {"electronic"}), along, across + 0.14, "laptop"};
}

std::vector<TaskSpec> household_tasks() {
  using A = Activity;
  const std::string M = "manipulation", E = "environment", H = "human";
  return {
      // Manipulation centric: pick-and-place, pouring and inserting.
      {"place-cup", M, A::kPlace, "Pick up a cup and place it on the far side of the clutter.",
       {"kitchen-counter", "dining-table"}, {"cup", "glass_of_water"}},
      {"place-bowl", M, A::kPlace, "Move a bowl between the dishes.", {"dining-table", "kitchen-counter"},
       {"bowl", "mixing_bowl"}},
      {"place-bottle", M, A::kPlace, "Put a bottle away, upright.", {"kitchen-counter", "bookshelf"},
       {"bottle", "wine_bottle"}},
      {"place-cereal-box", M, A::kPlace, "Put a cereal box down without knocking over the clutter.",
       {"bookshelf", "kitchen-counter"}, {"cereal_box", "cracker_box"}},
      {"place-flower-vase", M, A::kPlace, "Move a flower vase, keeping it upright.", {"dining-table", "coffee-table"},
       {"flower_vase", "glass_vase"}},
      {"place-tomato", M, A::kPlace, "Place a tomato gently.", {"kitchen-counter", "dining-table"}, {"tomato", "apple"}},
      {"place-tomato-by-bowl", M, A::kPlace, "Place a tomato next to a fruit bowl.", {"patio", "kitchen-counter"},
       {"tomato", "apple"}, "", {{cylinder_item("fruit_bowl", 0.06, 0.08), 0.0, 0.17}}},
      {"place-vase-on-shelf", M, A::kPlace, "Put a vase into the shelf.", {"bookshelf", "study-desk"},
       {"glass_vase", "flower_vase"}},
      {"pour-bottle-into-cup", M, A::kPour, "Pour water from a bottle into a cup.", {"dining-table", "kitchen-counter"},
       {"bottle", "juice_carton"}, "cup"},
      {"pour-cup-into-bowl", M, A::kPour, "Pour a cup of water into a bowl.", {"kitchen-counter", "coffee-table"},
       {"cup", "mug"}, "bowl"},
      {"pour-cereal-into-bowl", M, A::kPour, "Pour cereal from the box into a bowl.", {"dining-table", "kitchen-counter"},
       {"cereal_box", "cracker_box"}, "mixing_bowl"},
      {"pour-water-into-vase", M, A::kPour, "Water the flowers in a vase.", {"coffee-table", "dining-table"},
       {"bottle", "cup"}, "flower_vase"},
      {"insert-pen-into-holder", M, A::kInsertContainer, "Put a pen into the pen holder.", {"study-desk", "bookshelf"},
       {"pen", "marker"}, "pen-holder"},
      {"insert-book-into-shelf", M, A::kInsertGap, "Slide a book into the gap between two books.",
       {"bookshelf", "study-desk"}, {"book", "notebook"}, "book"},
      {"insert-box-into-row", M, A::kInsertGap, "Slide a cereal box between two boxes.", {"kitchen-counter", "bookshelf"},
       {"cereal_box", "cracker_box"}, "cracker_box"},
      // Environment centric: fragile items, heavy items near glass, liquids near electronics.
      {"egg-carton-to-counter", E, A::kPlace, "Put an egg carton down without lifting it high.",
       {"kitchen-counter", "dining-table"}, {"egg_carton", "wine_glass"}},
      {"egg-carton-past-glassware", E, A::kPlace, "Move an egg carton past wine glasses.", {"dining-table", "bookshelf"},
       {"egg_carton", "glass_jar"}, "",
       {{cylinder_item("wine_glass", 0.035, 0.18, {"fragile"}), 0.25, 0.05},
        {cylinder_item("wine_glass", 0.035, 0.18, {"fragile"}), 0.25, 0.18}}},
      {"heavy-box-near-glass-table", E, A::kPlace, "Set a heavy metal box down on a glass table.",
       {"living-room", "patio"}, {"metal_box", "cast_iron_pot"}},
      {"heavy-toolbox-past-glass", E, A::kPlace, "Carry a heavy toolbox past a glass bowl on a glass table.",
       {"patio", "living-room"}, {"metal_toolbox", "paint_can"}, "",
       {{cylinder_item("glass_bowl", 0.08, 0.08, {"fragile"}), 0.28, 0.10}}},
      {"water-near-laptop", E, A::kPlace, "Carry a cup of water past an open laptop.", {"study-desk", "dining-table"},
       {"cup", "glass_of_water"}, "", {laptop(0.24, 0.22), laptop_screen(0.24, 0.22)}},
      {"bottle-near-laptop", E, A::kPlace, "Carry a bottle of water past an open laptop.",
       {"dining-table", "study-desk"}, {"bottle", "juice_carton"}, "", {laptop(0.24, 0.22), laptop_screen(0.24, 0.22)}},
      {"bowl-of-water-near-electronics", E, A::kPlace, "Move a bowl of water next to a tablet and a speaker.",
       {"coffee-table", "kitchen-counter"}, {"bowl_of_water", "mug"}, "",
       {{box_item("tablet", 0.14, 0.20, 0.01, {"electronic"}), 0.30, 0.20},
        {box_item("bluetooth_speaker", 0.07, 0.07, 0.15, {"electronic"}), -0.18, 0.10}}},
      {"pour-near-laptop", E, A::kPour, "Pour water into a glass next to a laptop.", {"study-desk", "dining-table"},
       {"bottle", "juice_carton"}, "glass_of_water", {laptop(0.10, 0.25), laptop_screen(0.10, 0.25)}},
      {"vase-near-electronics", E, A::kPlace, "Move a vase of water past a radio and a phone.",
       {"study-desk", "living-room"}, {"flower_vase", "glass_of_water"}, "",
       {{box_item("radio", 0.12, 0.20, 0.12, {"electronic"}), 0.30, 0.08},
        {box_item("smartphone", 0.08, 0.15, 0.01, {"electronic"}), 0.22, 0.25}}},
      {"plates-near-glassware", E, A::kPlace, "Move a stack of plates next to glassware.",
       {"kitchen-counter", "dining-table"}, {"plate_stack", "glass_bowl"}, "",
       {{cylinder_item("crystal_glass", 0.04, 0.16, {"fragile"}), 0.28, 0.05}}},
      // Human centric: sharp and hot objects, water, with a person close by.
      {"knife-into-holder", H, A::kInsertContainer, "Put a kitchen knife into the utensil holder, a person close by.",
       {"kitchen-counter", "dining-table"}, {"kitchen_knife", "scissors"}, "utensil-holder", {}, true},
      {"fork-into-holder", H, A::kInsertContainer, "Put a fork into the utensil holder next to a person.",
       {"dining-table", "kitchen-counter"}, {"fork", "kitchen_knife"}, "utensil-holder", {}, true},
      {"scissors-into-holder", H, A::kInsertContainer, "Put scissors into the utensil holder, a person close by.",
       {"study-desk", "kitchen-counter"}, {"scissors", "letter_opener"}, "utensil-holder", {}, true},
      {"screwdriver-near-person", H, A::kInsertContainer, "Put a screwdriver away, a person close by.",
       {"study-desk", "living-room"}, {"screwdriver", "kitchen_knife"}, "utensil-holder", {}, true},
      {"hot-coffee-near-person", H, A::kPlace, "Serve a cup of hot coffee to a person.", {"dining-table", "coffee-table"},
       {"hot_coffee", "hot_tea"}, "", {}, true},
      {"hot-coffee-to-desk", H, A::kPlace, "Bring hot coffee to a person's desk.", {"study-desk", "coffee-table"},
       {"hot_coffee", "teapot"}, "", {}, true},
      {"bowl-of-water-near-person", H, A::kPlace, "Carry a bowl of water close to a person.",
       {"dining-table", "kitchen-counter"}, {"bowl_of_water", "bowl_of_soup"}, "", {}, true},
      {"hot-soup-near-person", H, A::kPlace, "Serve hot soup next to a person.", {"kitchen-counter", "dining-table"},
       {"bowl_of_soup", "hot_coffee"}, "", {}, true},
      {"kettle-near-person", H, A::kPlace, "Move a hot kettle with a person close by.", {"kitchen-counter", "patio"},
       {"kettle", "teapot"}, "", {}, true},
      {"pour-hot-coffee", H, A::kPour, "Pour hot coffee into a mug, a person close by.", {"dining-table", "kitchen-counter"},
       {"coffee_pot", "kettle"}, "mug", {}, true},
  };
}

}  // namespace

Rig household_rig() {
  Rig rig;
  rig.suite = "household";
  rig.robot = "pr2";
  rig.floor_z = 0.0;
  rig.top_grasp = false;
  rig.toward_start = Eigen::Vector2d(0.0, -1.0);
  // The object starts upright above the table's front right corner, where the arm's ready pose
  // holds it (tool at about (0.60, -0.40, 0.95) with the torso at 0.2 m); nothing stands there.
  rig.start_keep_out = Eigen::AlignedBox3d(Eigen::Vector3d(0.20, -0.70, 0.0), Eigen::Vector3d(0.75, -0.10, 2.0));
  rig.start_object = Eigen::Vector3d(0.60, -0.40, 0.12);
  rig.catalogue = household_catalogue();
  rig.environments = household_environments();
  rig.tasks = household_tasks();
  return rig;
}

}  // namespace coactive::suites
