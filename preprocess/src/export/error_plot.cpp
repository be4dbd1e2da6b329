#include "k10/preprocess/export/error_plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <unistd.h>

#include "k10/preprocess/pyramid/level_figures.hpp"
#include "k10/util/atomic_file.hpp"
#include "k10/util/input_error.hpp"

namespace k10 {
namespace {

// Reads the JSON figures from argv[1], draws two panels, saves to argv[2].
constexpr const char* kScript = R"PY(
import json, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
d = json.load(open(sys.argv[1]))
L = d["levels"]
n = [l["primitives"] for l in L]
fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
a.plot(n, [l["iou_before_relax"] for l in L], "o--", color="tab:gray", label="before relaxation")
a.plot(n, [l["iou"] for l in L], "o-", color="tab:blue", label="after relaxation")
a.set_xscale("log"); a.set_xlabel("primitives"); a.set_ylabel("IoU"); a.grid(True, alpha=.3)
a.legend(); a.set_title("IoU vs primitives")
b.plot(n, [l["hausdorff_vox"] for l in L], "s-", color="tab:red", label="Hausdorff (voxels)")
b.set_xscale("log"); b.set_xlabel("primitives"); b.set_ylabel("Hausdorff distance (voxels)")
b.grid(True, alpha=.3); b.set_title("greatest missing detail")
b2 = b.twinx(); b2.plot(n, [l["hausdorff_rel"] for l in L], alpha=0)
b2.set_ylabel("over bounding-box diagonal")
for ax in (a, b):
    for l in L:
        ax.annotate(str(l["level"]), (l["primitives"], ax.get_lines()[-1].get_ydata()[l["level"]]),
                    fontsize=7, xytext=(3, 3), textcoords="offset points")
fig.suptitle("%s  (k = %.3g, eps = %.3g)" % (d["source"], d["kernel"]["k"], d["kernel"]["eps"]))
fig.tight_layout()
fig.savefig(sys.argv[2], format=sys.argv[3])
)PY";

} // namespace

std::string levelFiguresJson(const Model& model) {
    nlohmann::json j;
    j["source"] = model.source;
    j["kernel"] = {{"k", model.kernel.radiusFactor},
                   {"eps", model.kernel.threshold},
                   {"fitted", model.kernel.fitted}};
    // Levels written by a build are all measured, so every entry has the plotted fields.
    j["levels"] = levelFigures(model);
    return j.dump();
}

void plotErrors(const Model& model, const std::string& out) {
    const std::string ext = std::filesystem::path(out).extension().string();
    if (ext != ".png" && ext != ".svg")
        throw InputError(out, "the plot must be a .png or .svg file");
    const auto dir = std::filesystem::temp_directory_path();
    const std::string stem = "k10_plot_" + std::to_string(::getpid());
    const std::string json = (dir / (stem + ".json")).string(),
                      script = (dir / (stem + ".py")).string();
    const std::string image = (dir / (stem + ext)).string();
    {
        std::ofstream(json) << levelFiguresJson(model);
        std::ofstream(script) << kScript;
    }
    // Debian's python3-matplotlib belongs to the system interpreter; a python3 found first on
    // PATH (pyenv, venv) may lack it.
    const std::string python =
        std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string cmd =
        python + " '" + script + "' '" + json + "' '" + image + "' " + ext.substr(1) + " 1>&2";
    const int rc = std::system(cmd.c_str());
    std::filesystem::remove(json);
    std::filesystem::remove(script);
    if (rc != 0 || !std::filesystem::exists(image)) {
        std::filesystem::remove(image);
        throw std::runtime_error("plot: python3-matplotlib failed (exit " + std::to_string(rc) +
                                 ")");
    }
    // Move into place atomically (the rendered file is copied through writeFileAtomically).
    std::ifstream in(image, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    writeFileAtomically(
        out, [&](std::ostream& os) { os.write(bytes.data(), std::streamsize(bytes.size())); });
    std::filesystem::remove(image);
}

} // namespace k10
