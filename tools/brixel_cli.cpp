// brixel_cli.cpp - the `brixel` command line tool.
//
//   brixel conform MESH [--voxel-size S] [--voxel-scale K] [--rays N] [--seed K] [--json FILE] [--image FILE]
//                       [--cascades N] [--max-bricks-per-update N] [--max-triangles-per-update N]
//                       [--index-format uint16|uint32]
//   brixel view MESH --mode MODE --image FILE [--cascades N] [--width W] [--height H] [--voxel-scale K]
//                    [--camera EX,EY,EZ,TX,TY,TZ] [--overlay LIST]   (tools/lab/view/view.h)
//   brixel render MESH --image FILE [--json FILE] [--samples AO,SHADOW] [--reference-samples N] [--cascades N]
//                      [--width W] [--height H] [--voxel-scale K] [--camera ...] [--max-iterations N]
//                      [--bias B] [--ao-distance D] [--light-radius R] [--seed K]   (tools/lab/render/render.h)
//   brixel soak [--frames N] [--seed K] [--harsh] [--max-triangles-per-update N] [--json FILE]
//                                                                   (tools/lab/soak/soak.h)
//   brixel bench MESH [--voxel-size S] [--rays N] [--repeat R] [--max-iterations N]
//                     [--light-brick-max-triangles N] [--max-triangles-per-update N] [--one-pass-trace]
//                     [--no-peers] [--no-accuracy] [--json FILE]   (tools/lab/bench/bench.h)
//   brixel bench --sweep [--out DIR] [--repeat R] [--rays N] [--quick] [--no-peers] [--no-accuracy] [--no-plot]
//                                                                   (tools/lab/sweep/sweep.h)
//
// MESH is a mesh file (OBJ, PLY, OFF, glTF, ...), proc:NAME (room|spheres|wall|smalltris|blob-N or a hard
// case) or mod:MODIFIER:MESH (scene.h). Bakes one 64^3
// cascade (or N nested ones) on the Vulkan backend (headless device, validation on), measures it against Embree, prints a
// summary with PASS/FAIL per bound (check_bounds, docs/conformance.md), writes JSON and a PNG of the traced field.
// Exit status: 0 when the run completed (even if a bound failed), 1 on an error, 2 on bad arguments.
#include <cerrno>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "brixel_conformance/conform.h"
#include "brixel_conformance/fit.h"
#include "brixel_conformance/image.h"
#include "brixel_conformance/json.h"
#include "brixel_conformance/vulkan_host.h"
#include "bench.h"
#include "render.h"
#include "soak.h"
#include "sweep.h"
#include "view.h"

#ifndef BRIXEL_DATA_DIR
#define BRIXEL_DATA_DIR "data/meshes"
#endif
#ifndef BRIXEL_SOURCE_DIR
#define BRIXEL_SOURCE_DIR "."
#endif

namespace {

const char* kUsage =
    "usage: brixel conform MESH [--voxel-size S] [--voxel-scale K] [--rays N] [--seed K | --seeds A,B,..]\n"
    "                      [--json FILE]\n"
    "                      [--image FILE] [--cascades N] [--max-bricks-per-update N]\n"
    "                      [--max-triangles-per-update N] [--index-format uint16|uint32]\n"
    "  MESH            mesh file (OBJ, PLY, OFF, glTF), proc:room | proc:spheres | proc:wall | proc:smalltris |\n"
    "                  proc:blob-N | proc:HARD (a hard case: thin-box, foliage, ..., docs/conformance.md),\n"
    "                  or mod:MODIFIER:MESH with MODIFIER one of flip-half, duplicate, far-1e4, far-1e5,\n"
    "                  scale-1e-4, scale-1e4 (modifiers nest: mod:flip-half:mod:far-1e5:bunny.obj)\n"
    "  --voxel-size S  voxel edge in world units (default: fit the scene in one 64^3 cascade); with\n"
    "                  --cascades, of the coarsest cascade\n"
    "  --voxel-scale K the voxel size (fitted, or --voxel-size) times K > 0 (default 1; 3: 3x coarser)\n"
    "  --index-format F  uint32 (default) or uint16 indices for the bake's index buffer (uint16: an error\n"
    "                  when an index is above 65535)\n"
    "  --cascades N    N static cascades (1..8, default 1) nested around the scene's centre: the coarsest is\n"
    "                  the one-cascade fit, each finer one has half the voxel size; 0 is the finest\n"
    "  --max-bricks-per-update N  brick budget of one update (default: sized to the scene); smaller\n"
    "                  budgets defer work to later updates\n"
    "  --max-triangles-per-update N  triangle buffer of one cascade build (default: the scene's\n"
    "                  triangles); fewer split the bake over updates, references scaled alike\n"
    "  --rays N        measurement rays (default 20000)\n"
    "  --seed K        ray seed (default 1)\n"
    "  --seeds A,B,..  several ray seeds on one bake: one summary each (the JSON is then an array)\n"
    "  --json FILE     write the measurement as JSON\n"
    "  --image FILE    write a PNG of the traced field (normals as colours)\n"
    "usage: brixel view MESH --mode MODE --image FILE [--cascades N] [--width W] [--height H]\n"
    "                   [--voxel-scale K] [--camera EX,EY,EZ,TX,TY,TZ] [--overlay LIST]\n"
    "  a debug view of the baked field (shaders_hlsl/brixel_views.hlsli) from a camera, as a PNG\n"
    "  --mode MODE     normal | distance | uvw | iterations | gradient | brick | cascade | aabb\n"
    "  --image FILE    the PNG to write\n"
    "  --cascades N    N static cascades nested around the scene's centre (as conform; default 1)\n"
    "  --width W, --height H  picture size in pixels (default 512 x 512)\n"
    "  --voxel-scale K the fitted voxel size times K > 0 (default 1)\n"
    "  --camera E,T    eye and target (world; default: conform's camera, the scene in view)\n"
    "  --overlay LIST  box wireframes over the view, comma-separated: cascades, tree-root, tree-middle,\n"
    "                  tree-bottom (the AABB tree's levels), boxes (the instance's AABB)\n"
    "usage: brixel render MESH --image FILE [--json FILE] [--samples AO,SHADOW] [--reference-samples N]\n"
    "                     [--cascades N] [--width W] [--height H] [--voxel-scale K] [--camera E,T]\n"
    "                     [--max-iterations N] [--bias B] [--ao-distance D] [--light-radius R] [--seed K]\n"
    "  ambient occlusion and soft shadows from the field (shaders_hlsl/brixel_effects.hlsli) at the surface\n"
    "  the camera sees, against Embree's estimates from the triangles; a PNG of field | Embree | error x 4\n"
    "  (AO row, shadow row) and the errors and times as JSON\n"
    "  --samples A,S   the field's AO and shadow rays per pixel (default 32,16)\n"
    "  --reference-samples N  Embree's rays per pixel for each effect (default 256)\n"
    "  --width W, --height H  picture size in pixels (default 256 x 256); other options as view\n"
    "  --max-iterations N, --bias B  steps per effect ray (default 128), start offset in brixels (default 1)\n"
    "  --ao-distance D, --light-radius R  world (default: the scene's, docs/effects.md)\n"
    "  --seed K        the samples' seed (default 1)\n"
    "usage: brixel soak [--frames N] [--seed K] [--harsh] [--max-triangles-per-update N] [--json FILE]\n"
    "  seeded scenario on 3 cascades (static and dynamic instances of the bunny, the teapot and a sphere,\n"
    "  centre steps and teleports, small budgets); every 100 frames the field is compared with a fresh bake\n"
    "  --frames N      frames (default 2000)\n"
    "  --seed K        scenario seed (default 1)\n"
    "  --harsh         a tenth of a full bake per update, teleports onto the meshes, the atlas within 10%\n"
    "                  of full, near max_instances instances, dynamic instances on every cascade\n"
    "  --max-triangles-per-update N  the soak context's triangle buffer (default 262144); below what a\n"
    "                  cascade's build needs, builds are split over updates\n"
    "  --json FILE     write the report as JSON\n"
    "usage: brixel bench MESH [--voxel-size S] [--rays N] [--repeat R] [--max-iterations N]\n"
    "                    [--light-brick-max-triangles N] [--max-triangles-per-update N] [--one-pass-trace]\n"
    "                    [--no-peers] [--no-accuracy] [--json FILE]\n"
    "  Brixel's bake (GPU timestamps per pass) and trace against OpenVDB meshToLevelSet (voxel = brixel,\n"
    "  half width 3, all cores) and Embree rtcIntersect1 (all cores) on the same mesh and rays; ratios\n"
    "  --repeat R      timed runs of each after one warm-up, medians reported (default 5)\n"
    "  --rays N        conformance rays traced by Brixel and Embree (default 20000)\n"
    "  --max-iterations N  bx_trace_desc.max_iterations (default 1024)\n"
    "  --light-brick-max-triangles N  bx_context_desc.light_brick_max_triangles (0..128, default 32):\n"
    "                  light bricks (at most N triangles) get exact distances everywhere, heavy ones near\n"
    "                  their triangles (and the nearest triangles of nearby exact brixels elsewhere)\n"
    "  --max-triangles-per-update N  as for conform: a bake split over updates with smaller scratch\n"
    "  --one-pass-trace  bx_trace without a scratch buffer: one pass instead of the wavefront\n"
    "  --no-peers      Brixel only;  --no-accuracy  skip the distance measures (large meshes)\n"
    "usage: brixel bench --sweep [--out DIR] [--repeat R] [--rays N] [--quick] [--no-peers] [--no-accuracy]\n"
    "                    [--no-plot]\n"
    "  the bunny at the defaults and with one of light=0|8|128, iters=8|16|32|64, voxel=1.5x|2x|3x (x the\n"
    "  fitted voxel), then proc:blob-4k|16k|64k|256k|1m; peers once per (mesh, voxel size), reused by the\n"
    "  rows that share them; writes DIR/sweep.csv, DIR/sweep.json and, with tools/lab/sweep/plot_bench.py\n"
    "  (python3 with matplotlib; $BRIXEL_PYTHON picks one), DIR/*.png. Every row measures the distances\n"
    "  (blob-256k: ~8 s of CPU). The bunny is read from $BRIXEL_DATA_DIR (default: the source tree)\n"
    "  --out DIR       output folder (default build/sweep)\n"
    "  --repeat R      as above (default 5; 1 with --quick);  --rays N  (default 20000; 2000 with --quick)\n"
    "  --quick         the bunny's default, light=8 and iters=16 rows and proc:blob-4k only\n"
    "  --no-plot       do not run the plot script\n"
    "  exit status of all: 0 when the run completed (even if a bound failed), 1 on an error, 2 on bad arguments\n";

struct UsageError {
    std::string message;
};

double parse_number(const std::string& flag, const std::string& text, bool integer) {
    errno = 0;
    char* end = nullptr;
    double v = integer ? double(std::strtoull(text.c_str(), &end, 10)) : std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || errno != 0 || !std::isfinite(v) || (integer && text[0] == '-'))
        throw UsageError{flag + " expects " + (integer ? "a non-negative integer" : "a number") + ", got '" + text + "'"};
    return v;
}

// An integer option in [lo, hi] (UsageError otherwise).
uint32_t integer_in(const std::string& flag, const std::string& text, double lo, double hi) {
    double v = parse_number(flag, text, true);
    if (v < lo || v > hi)
        throw UsageError{flag + " must be in " + std::to_string(uint64_t(lo)) + ".." + std::to_string(uint64_t(hi))};
    return uint32_t(v);
}

// A number option > 0 (UsageError otherwise).
float positive(const std::string& flag, const std::string& text) {
    double v = parse_number(flag, text, false);
    if (!(v > 0)) throw UsageError{flag + " must be > 0"};
    return float(v);
}

// The arguments after the command, one at a time; value() takes the next one as the current option's value.
class ArgList {
public:
    ArgList(int argc, char** argv) : argc_(argc), argv_(argv) {}
    bool next() {
        if (i_ >= argc_) return false;
        arg_ = argv_[i_++];
        return true;
    }
    const std::string& arg() const { return arg_; }
    std::string value() {
        if (i_ >= argc_) throw UsageError{arg_ + " needs a value"};
        return argv_[i_++];
    }

private:
    int argc_;
    char** argv_;
    int i_ = 2;  // argv[1] is the command
    std::string arg_;
};

// An argument none of a command's options took: -h / --help prints the usage and exits; any other option
// is an error (`unknown` begins its message); anything else is the MESH, given once (mesh == nullptr: the
// command takes no MESH, and the argument is an error too).
void other_argument(const std::string& arg, const std::string& unknown, std::string* mesh) {
    if (arg == "-h" || arg == "--help") {
        std::cout << kUsage;
        std::exit(0);
    }
    if (!mesh || (!arg.empty() && arg[0] == '-')) throw UsageError{unknown + " '" + arg + "'"};
    if (!mesh->empty()) throw UsageError{"more than one MESH given ('" + *mesh + "' and '" + arg + "')"};
    *mesh = arg;
}

// Where the bundled meshes are read from: $BRIXEL_DATA_DIR, or the source tree's.
std::string data_dir() {
    const char* d = std::getenv("BRIXEL_DATA_DIR");
    return d ? d : BRIXEL_DATA_DIR;
}

// Load MESH (a mesh file or proc:NAME) and say what was loaded.
bxc::Scene load_mesh(const std::string& mesh) {
    bxc::Scene scene = bxc::load_scene(mesh);
    std::cerr << "scene: " << scene.name << ", " << scene.triangle_count() << " triangles\n";
    return scene;
}

// Write a command's JSON report to path (--json FILE), if one was given.
void write_json(const std::string& path, const std::string& json) {
    if (path.empty()) return;
    bxc::write_text_file(path, json);
    std::cout << "wrote " << path << "\n";
}

struct Args {
    std::string mesh, json, image;
    float voxel_scale = 1.0f;  // x the fitted (or given) voxel size
    std::vector<uint64_t> seeds;  // --seeds; empty: options.seed alone
    bxc::ConformOptions options;
};

Args parse_conform(int argc, char** argv) {
    Args a;
    ArgList args(argc, argv);
    while (args.next()) {
        const std::string& arg = args.arg();
        if (arg == "--voxel-size") {
            a.options.voxel_size = positive(arg, args.value());
        } else if (arg == "--voxel-scale") {
            a.voxel_scale = positive(arg, args.value());
        } else if (arg == "--index-format") {
            std::string f = args.value();
            if (f == "uint16") a.options.bake.index_format = BX_INDEX_FORMAT_UINT16;
            else if (f == "uint32") a.options.bake.index_format = BX_INDEX_FORMAT_UINT32;
            else throw UsageError{"--index-format expects uint16 or uint32, got '" + f + "'"};
        } else if (arg == "--cascades") {
            a.options.cascades = integer_in(arg, args.value(), 1, BX_MAX_CASCADES);
        } else if (arg == "--max-bricks-per-update") {
            a.options.bake.max_bricks_per_update = integer_in(arg, args.value(), 1, 16777216);
        } else if (arg == "--max-triangles-per-update") {
            a.options.bake.max_triangles_per_update = integer_in(arg, args.value(), 1, 0x7FFFFFFF);
        } else if (arg == "--rays") {
            a.options.rays = integer_in(arg, args.value(), 1, 100000000);
        } else if (arg == "--seed") {
            a.options.seed = uint64_t(parse_number(arg, args.value(), true));
        } else if (arg == "--seeds") {
            std::string list = args.value();
            a.seeds.clear();
            for (size_t at = 0; at <= list.size();) {
                size_t comma = std::min(list.find(',', at), list.size());
                a.seeds.push_back(uint64_t(parse_number(arg, list.substr(at, comma - at), true)));
                at = comma + 1;
            }
        } else if (arg == "--json") {
            a.json = args.value();
        } else if (arg == "--image") {
            a.image = args.value();
        } else {
            other_argument(arg, "unknown option", &a.mesh);
        }
    }
    if (a.mesh.empty()) throw UsageError{"conform needs a MESH"};
    a.options.image_path = a.image;
    return a;
}

int conform(const Args& a) {
    bxc::Scene scene = load_mesh(a.mesh);
    bxc::ConformOptions options = a.options;
    if (a.voxel_scale != 1.0f) {
        options.voxel_size = bxc::fit_cascade(scene, options.voxel_size).voxel_size * a.voxel_scale;
        std::cerr << "voxel size: " << options.voxel_size << " (x" << a.voxel_scale << ")\n";
    }
    bxc::VulkanHeadless vk(/*enable_validation=*/true);
    std::vector<uint64_t> seeds = a.seeds.empty() ? std::vector<uint64_t>{options.seed} : a.seeds;
    std::vector<bxc::Measurement> ms = bxc::run_conformance_seeds(scene, vk.host(), options, seeds, &std::cerr);
    std::string json = ms.size() == 1 ? bxc::to_json(ms[0]) : "[\n";
    for (size_t i = 0; i < ms.size(); ++i) {
        if (ms.size() > 1) std::cout << (i ? "\n" : "") << "seed        " << ms[i].seed << "\n";
        bxc::print_summary(ms[i], std::cout);
        if (ms.size() > 1) json += bxc::to_json(ms[i]) + (i + 1 < ms.size() ? ",\n" : "\n]\n");
    }
    write_json(a.json, json);
    if (!a.image.empty()) std::cout << "wrote " << a.image << "\n";
    return 0;
}

// What `view` and `render` share: the scene, its bake and the camera.
struct PictureArgs {
    std::string mesh, image;
    uint32_t cascades = 1, width = 512, height = 512;
    float voxel_scale = 1.0f;
    bool camera_given = false;
    float camera[6] = {0, 0, 0, 0, 0, 0};  // eye, target (world)
};

// Takes arg (and its value) when it is one of PictureArgs' options; false otherwise.
bool parse_picture_argument(ArgList& args, PictureArgs& a) {
    const std::string& arg = args.arg();
    if (arg == "--image") {
        a.image = args.value();
    } else if (arg == "--cascades") {
        a.cascades = integer_in(arg, args.value(), 1, BX_MAX_CASCADES);
    } else if (arg == "--width") {
        a.width = integer_in(arg, args.value(), 1, 8192);
    } else if (arg == "--height") {
        a.height = integer_in(arg, args.value(), 1, 8192);
    } else if (arg == "--voxel-scale") {
        a.voxel_scale = positive(arg, args.value());
    } else if (arg == "--camera") {
        const std::string list = args.value();
        size_t at = 0;
        for (int k = 0; k < 6; ++k) {
            const size_t comma = k < 5 ? list.find(',', at) : list.size();
            if (comma == std::string::npos) throw UsageError{"--camera expects six numbers EX,EY,EZ,TX,TY,TZ"};
            a.camera[k] = float(parse_number(arg, list.substr(at, comma - at), false));
            at = comma + 1;
        }
        a.camera_given = true;
    } else {
        return false;
    }
    return true;
}

// The scene of a picture baked on the GPU (validation on), and the camera's rays into its coarsest cascade.
struct Picture {
    bxc::Scene scene;
    bxc::VulkanHeadless vk{/*enable_validation=*/true};
    std::unique_ptr<bxc::GpuField> field;
    bxc::Camera camera;
    bxc::CameraRays rays;
    bxc::Grid grid;  // the coarsest cascade's
};

void make_picture(const PictureArgs& a, Picture& p) {
    p.scene = load_mesh(a.mesh);
    float voxel_size = 0.0f;  // fitted
    if (a.voxel_scale != 1.0f) voxel_size = bxc::fit_cascade(p.scene, 0.0f).voxel_size * a.voxel_scale;
    std::vector<bxc::CascadeFit> fits = bxc::fit_cascades(p.scene, voxel_size, a.cascades);
    p.field.reset(new bxc::GpuField(p.vk.host(), p.scene, fits));
    p.grid = p.field->readback().grid();
    p.camera = bxc::default_camera(p.scene);
    if (a.camera_given) {
        p.camera.eye = glm::vec3(a.camera[0], a.camera[1], a.camera[2]);
        p.camera.target = glm::vec3(a.camera[3], a.camera[4], a.camera[5]);
    }
    p.rays = bxc::camera_rays(p.camera, p.grid, a.width, a.height);
}

struct ViewArgs {
    PictureArgs picture;
    bxlab::ViewOptions options;
};

ViewArgs parse_view(int argc, char** argv) {
    ViewArgs a;
    bool mode_given = false;
    ArgList args(argc, argv);
    while (args.next()) {
        const std::string& arg = args.arg();
        if (arg == "--mode") {
            const std::string name = args.value();
            try {
                a.options.mode = bxlab::view_mode(name);
            } catch (const std::invalid_argument&) {
                throw UsageError{"--mode expects one of normal distance uvw iterations gradient brick cascade aabb, got '" +
                                 name + "'"};
            }
            mode_given = true;
        } else if (arg == "--overlay") {
            const std::string list = args.value();
            try {
                a.options.overlays = bxlab::overlay_bits(list);
            } catch (const std::invalid_argument&) {
                throw UsageError{"--overlay expects a comma-separated list of cascades tree-root tree-middle "
                                 "tree-bottom boxes, got '" + list + "'"};
            }
        } else if (!parse_picture_argument(args, a.picture)) {
            other_argument(arg, "unknown view argument", &a.picture.mesh);
        }
    }
    if (a.picture.mesh.empty()) throw UsageError{"view needs a MESH"};
    if (!mode_given) throw UsageError{"view needs --mode"};
    if (a.picture.image.empty()) throw UsageError{"view needs --image FILE"};
    return a;
}

int view(const ViewArgs& a) {
    Picture pic;
    make_picture(a.picture, pic);
    const bxc::Grid& grid = pic.grid;
    const bxc::Camera& camera = pic.camera;
    const bxc::CameraRays& cam = pic.rays;
    const uint32_t width = a.picture.width, height = a.picture.height;
    bxlab::ViewOptions options = a.options;
    // The DISTANCE ramp spans the coarsest cascade's box as the eye sees it: from the distance of its
    // nearest possible point to that of its farthest.
    const float diagonal = grid.voxel_size * float(BX_CASCADE_RES) * std::sqrt(3.0f);
    const glm::vec3 box_centre = grid.grid_min + 0.5f * grid.voxel_size * float(BX_CASCADE_RES);
    options.distance_min = std::max(0.0f, glm::length(box_centre - camera.eye) - 0.5f * diagonal);
    options.distance_range = diagonal;
    options.edge_brixels = 0.5f;  // wide enough to see at a few pixels per voxel
    // Overlay edges about a pixel wide either side; the boxes are the bake's one instance's AABB.
    options.overlay_angle = std::tan(glm::radians(0.5f * camera.fov_deg)) * 2.0f / float(height);
    const bxc::Aabb bounds = bxc::scene_bounds(pic.scene);
    options.boxes = {bounds.min, bounds.max};
    const std::vector<bxlab::RayView> views = bxlab::run_view(*pic.field, cam.rays, options);
    std::vector<uint8_t> rgb(size_t(width) * height * 3, 0);
    for (size_t i = 0; i < rgb.size(); i += 3) rgb[i] = rgb[i + 1] = rgb[i + 2] = 20;  // no ray: outside the field
    size_t hits = 0;
    for (size_t i = 0; i < views.size(); ++i) {
        uint8_t* px = &rgb[size_t(cam.pixels[i]) * 3];
        for (int k = 0; k < 3; ++k) px[k] = uint8_t(views[i].rgba >> (8 * k));
        hits += views[i].value != 0xFFFFFFFFu ? 1 : 0;  // a miss's value
    }
    bxc::write_png(a.picture.image, width, height, rgb);
    const uint32_t messages = pic.vk.validation_messages();
    std::cout << "view " << bxlab::view_mode_names()[a.options.mode] << ": " << hits << " of " << cam.rays.size()
              << " rays hit, "
              << pic.field->readback().cascade_count() << " cascade(s), " << messages << " validation messages\n"
              << "wrote " << a.picture.image << "\n";
    return messages == 0 ? 0 : 1;
}

struct RenderArgs {
    PictureArgs picture;
    std::string json;
    uint32_t ao_samples = 0, shadow_samples = 0, max_iterations = 0;  // 0: the default
    uint32_t reference_samples = 256, seed = 1;
    float bias_brixels = 0.0f;  // 0: the default
    float ao_distance = 0.0f, light_radius = -1.0f;  // world; 0 / negative: the scene's default
};

RenderArgs parse_render(int argc, char** argv) {
    RenderArgs a;
    a.picture.width = a.picture.height = 256;
    ArgList args(argc, argv);
    while (args.next()) {
        const std::string& arg = args.arg();
        if (arg == "--json") {
            a.json = args.value();
        } else if (arg == "--samples") {
            const std::string list = args.value();
            const size_t comma = list.find(',');
            if (comma == std::string::npos) throw UsageError{"--samples expects AO,SHADOW (two counts)"};
            a.ao_samples = integer_in(arg, list.substr(0, comma), 1, 4096);
            a.shadow_samples = integer_in(arg, list.substr(comma + 1), 1, 4096);
        } else if (arg == "--reference-samples") {
            a.reference_samples = integer_in(arg, args.value(), 1, 65536);
        } else if (arg == "--max-iterations") {
            a.max_iterations = integer_in(arg, args.value(), 1, 1u << 20);
        } else if (arg == "--bias") {
            a.bias_brixels = positive(arg, args.value());
        } else if (arg == "--ao-distance") {
            a.ao_distance = positive(arg, args.value());
        } else if (arg == "--light-radius") {
            a.light_radius = float(parse_number(arg, args.value(), false));
            if (!(a.light_radius >= 0.0f)) throw UsageError{"--light-radius expects a number >= 0"};
        } else if (arg == "--seed") {
            a.seed = integer_in(arg, args.value(), 0, 0x7FFFFFFF);
        } else if (!parse_picture_argument(args, a.picture)) {
            other_argument(arg, "unknown render argument", &a.picture.mesh);
        }
    }
    if (a.picture.mesh.empty()) throw UsageError{"render needs a MESH"};
    if (a.picture.image.empty()) throw UsageError{"render needs --image FILE"};
    return a;
}

std::string effect_json(const bxlab::EffectScore& s, const std::string& settings) {
    return "{\"mean_abs_error\": " + bxc::json_number(s.mean_abs_error) +
           ", \"p95_abs_error\": " + bxc::json_number(s.p95_abs_error) +
           ", \"max_abs_error\": " + bxc::json_number(s.max_abs_error) + ", \"ms\": " + bxc::json_number(s.ms) +
           ", \"embree_ms\": " + bxc::json_number(s.embree_ms) + ", \"settings\": {" + settings + "}}";
}

int render(const RenderArgs& a) {
    Picture pic;
    make_picture(a.picture, pic);
    bxlab::RenderOptions options;
    options.effects = bxlab::default_effect_options(pic.scene);
    if (a.ao_samples) options.effects.ao_samples = a.ao_samples;
    if (a.shadow_samples) options.effects.shadow_samples = a.shadow_samples;
    if (a.max_iterations) options.effects.max_iterations = a.max_iterations;
    if (a.bias_brixels > 0.0f) options.effects.bias_brixels = a.bias_brixels;
    if (a.ao_distance > 0.0f) options.effects.ao_distance = a.ao_distance;
    if (a.light_radius >= 0.0f) options.effects.light_radius = a.light_radius;
    options.reference_samples = a.reference_samples;
    options.seed = a.seed;
    const bxlab::RenderResult r = bxlab::run_render(*pic.field, pic.scene, pic.rays, options);
    bxc::write_png(a.picture.image, 3 * r.width, 2 * r.height, r.rgb);
    const uint32_t messages = pic.vk.validation_messages();
    const bxlab::EffectOptions& e = options.effects;
    const std::string common = "\"max_iterations\": " + std::to_string(e.max_iterations) +
                               ", \"bias_brixels\": " + bxc::json_number(e.bias_brixels) +
                               ", \"cascades\": " + std::to_string(a.picture.cascades) +
                               ", \"reference_samples\": " + std::to_string(options.reference_samples) +
                               ", \"gpu_timestamps\": " + (r.timestamps ? "true" : "false");
    const std::string light = "[" + bxc::json_number(e.light_centre.x) + ", " + bxc::json_number(e.light_centre.y) +
                              ", " + bxc::json_number(e.light_centre.z) + "]";
    const std::string json =
        "{\"mesh\": " + bxc::json_quote(pic.scene.name) + ", \"width\": " + std::to_string(r.width) +
        ", \"height\": " + std::to_string(r.height) + ", \"surface_pixels\": " + std::to_string(r.surface_pixels) +
        ",\n \"ao\": " +
        effect_json(r.ao, "\"samples\": " + std::to_string(e.ao_samples) +
                              ", \"distance\": " + bxc::json_number(e.ao_distance) + ", " + common) +
        ",\n \"shadow\": " +
        effect_json(r.shadow, "\"samples\": " + std::to_string(e.shadow_samples) + ", \"light_centre\": " + light +
                                  ", \"light_radius\": " + bxc::json_number(e.light_radius) + ", " + common) +
        ",\n \"validation_errors\": " + std::to_string(messages) + ", \"device\": " +
        bxc::json_quote(pic.vk.device_name()) + "}\n";
    std::cout << "render " << pic.scene.name << ": " << r.surface_pixels << " pixels see the mesh, "
              << a.picture.cascades << " cascade(s)\n"
              << "  ao      mean " << r.ao.mean_abs_error << "  p95 " << r.ao.p95_abs_error << "  max "
              << r.ao.max_abs_error << "  field " << r.ao.ms << " ms (" << e.ao_samples << " rays/pixel), Embree "
              << r.ao.embree_ms << " ms (" << options.reference_samples << ")\n"
              << "  shadow  mean " << r.shadow.mean_abs_error << "  p95 " << r.shadow.p95_abs_error << "  max "
              << r.shadow.max_abs_error << "  field " << r.shadow.ms << " ms (" << e.shadow_samples
              << " rays/pixel), Embree " << r.shadow.embree_ms << " ms (" << options.reference_samples << ")\n"
              << "  " << messages << " validation messages, " << pic.vk.device_name() << "\n"
              << "wrote " << a.picture.image << "\n";
    write_json(a.json, json);
    return messages == 0 ? 0 : 1;
}

struct SoakArgs {
    bxlab::SoakOptions options;
    std::string json;
};

SoakArgs parse_soak(int argc, char** argv) {
    SoakArgs a;
    a.options.data_dir = data_dir();
    ArgList args(argc, argv);
    while (args.next()) {
        const std::string& arg = args.arg();
        if (arg == "--frames") {
            a.options.frames = integer_in(arg, args.value(), 1, 10000000);
        } else if (arg == "--seed") {
            a.options.seed = uint64_t(parse_number(arg, args.value(), true));
        } else if (arg == "--json") {
            a.json = args.value();
        } else if (arg == "--harsh") {
            a.options.harsh = true;
        } else if (arg == "--max-triangles-per-update") {
            a.options.max_triangles = integer_in(arg, args.value(), 1, 0x7FFFFFFF);
        } else {
            other_argument(arg, "unknown soak argument", nullptr);
        }
    }
    return a;
}

struct BenchArgs {
    std::string mesh, json;
    bxlab::BenchOptions options;
    bool sweep = false, plot = true;
    bxlab::SweepOptions sweep_options;
    std::vector<std::string> single_only;  // options given that only a single bench takes
    std::vector<std::string> sweep_only;   // options given that only --sweep takes
};

BenchArgs parse_bench(int argc, char** argv) {
    BenchArgs a;
    ArgList args(argc, argv);
    while (args.next()) {
        const std::string& arg = args.arg();
        if (arg == "--voxel-size") {
            a.options.voxel_size = positive(arg, args.value());
            a.single_only.push_back(arg);
        } else if (arg == "--rays") {
            a.options.rays = integer_in(arg, args.value(), 1, 100000000);
            a.sweep_options.rays = a.options.rays;
        } else if (arg == "--repeat") {
            a.options.repeat = integer_in(arg, args.value(), 1, 1000);
            a.sweep_options.repeat = a.options.repeat;
        } else if (arg == "--max-iterations") {
            a.options.bake.max_iterations = integer_in(arg, args.value(), 1, 1000000);
            a.single_only.push_back(arg);
        } else if (arg == "--one-pass-trace") {
            a.options.bake.wavefront = false;
            a.single_only.push_back(arg);
        } else if (arg == "--light-brick-max-triangles") {
            a.options.bake.light_brick_max_triangles = integer_in(arg, args.value(), 0, BX_LIGHT_BRICK_MAX_TRIANGLES_LIMIT);
            a.single_only.push_back(arg);
        } else if (arg == "--max-triangles-per-update") {
            a.options.bake.max_triangles_per_update = integer_in(arg, args.value(), 1, 0x7FFFFFFF);
            a.single_only.push_back(arg);
        } else if (arg == "--seed") {
            a.options.seed = uint64_t(parse_number(arg, args.value(), true));
            a.sweep_options.seed = a.options.seed;
        } else if (arg == "--no-peers") {
            a.options.peers = false;
            a.sweep_options.peers = false;
        } else if (arg == "--no-accuracy") {
            a.options.accuracy = false;
            a.sweep_options.accuracy = false;
        } else if (arg == "--json") {
            a.json = args.value();
            a.single_only.push_back(arg);
        } else if (arg == "--sweep") {
            a.sweep = true;
        } else if (arg == "--out") {
            a.sweep_options.out_dir = args.value();
            if (a.sweep_options.out_dir.empty()) throw UsageError{"--out needs a folder"};
            a.sweep_only.push_back(arg);
        } else if (arg == "--quick") {
            a.sweep_options.quick = true;
            a.sweep_only.push_back(arg);
        } else if (arg == "--no-plot") {
            a.plot = false;
            a.sweep_only.push_back(arg);
        } else {
            other_argument(arg, "unknown bench option", &a.mesh);
        }
    }
    if (a.sweep) {
        if (!a.mesh.empty()) throw UsageError{"bench --sweep takes no MESH (got '" + a.mesh + "')"};
        if (!a.single_only.empty()) throw UsageError{a.single_only[0] + " is not an option of bench --sweep"};
        a.sweep_options.data_dir = data_dir();
        if (a.plot) a.sweep_options.plot_script = std::string(BRIXEL_SOURCE_DIR) + "/tools/lab/sweep/plot_bench.py";
        return a;
    }
    if (!a.sweep_only.empty()) throw UsageError{a.sweep_only[0] + " needs --sweep"};
    if (a.mesh.empty()) throw UsageError{"bench needs a MESH"};
    return a;
}

int sweep(const BenchArgs& a) {
    bxc::VulkanHeadless vk(/*enable_validation=*/true);
    bxlab::SweepReport r = bxlab::run_sweep(vk.host(), a.sweep_options, &std::cerr);
    std::cout << "sweep: " << r.results.size() << " rows in " << r.wall_s << " s\n";
    std::cout << "wrote " << r.csv_path << "\nwrote " << r.json_path << "\n";
    if (r.plot_status > 0) {
        std::cerr << "brixel: error: the plot script failed (exit status " << r.plot_status
                  << "; needs python3 with matplotlib): " << a.sweep_options.plot_script << "\n";
        return 1;
    }
    if (r.plot_status == 0) std::cout << "wrote the plots into " << a.sweep_options.out_dir << "\n";
    return 0;
}

int bench(const BenchArgs& a) {
    if (a.sweep) return sweep(a);
    bxc::Scene scene = load_mesh(a.mesh);
    bxc::VulkanHeadless vk(/*enable_validation=*/true);
    bxlab::BenchResult r = bxlab::run_bench(scene, vk.host(), a.options, &std::cerr);
    bxlab::print_bench(r, std::cout);
    write_json(a.json, bxlab::to_json(r));
    return 0;
}

int soak(const SoakArgs& a) {
    bxc::VulkanHeadless vk(/*enable_validation=*/true);
    bxlab::SoakResult r = bxlab::run_soak(vk.host(), a.options, std::cout, std::cerr);
    write_json(a.json, r.json);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        if (argc < 2) throw UsageError{"no command given"};
        std::string cmd = argv[1];
        if (cmd == "-h" || cmd == "--help" || cmd == "help") {
            std::cout << kUsage;
            return 0;
        }
        if (cmd == "soak") return soak(parse_soak(argc, argv));
        if (cmd == "view") return view(parse_view(argc, argv));
        if (cmd == "render") return render(parse_render(argc, argv));
        if (cmd == "bench") return bench(parse_bench(argc, argv));
        if (cmd != "conform") throw UsageError{"unknown command '" + cmd + "'"};
        return conform(parse_conform(argc, argv));
    } catch (const UsageError& e) {
        std::cerr << "brixel: " << e.message << "\n" << kUsage;
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "brixel: error: " << e.what() << "\n";
        return 1;
    }
}
