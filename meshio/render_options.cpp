// render_options.cpp: the directives before WorldBegin that set up the render: Camera, and
// Film, Sampler, Integrator and the other options with their pbrt defaults.
#include "meshio/parser.h"

#include <fmt/format.h>

#include <cmath>

namespace mltedit {

void SceneParser::camera(const Token& word, Lexer& lexer) {
    require_options(word);
    Token type = expect_string(lexer, word, "a camera type");
    ParamList params = ParamList::parse(lexer);
    params.set_context("Camera \"" + type.text + "\"");
    if (type.text != "perspective")
        throw SceneError(type.loc, "camera type \"" + type.text +
                                       "\" is not supported (only \"perspective\")");
    CameraDesc& cam = scene_.camera;
    Mat4 camera_to_world;
    if (!inverse(state_.ctm, camera_to_world))
        throw SceneError(word.loc, "the transform at Camera is singular (it must map world to "
                                   "camera space)");
    cam.camera_to_world = to_transform(camera_to_world);
    cam.loc = word.loc;
    coordinate_systems_["camera"] = camera_to_world;

    if (const Param* fov = params.find("fov")) {
        cam.fov_degrees = params.get_float("fov", 90, Range::Positive);
        if (cam.fov_degrees >= 180)
            params.fail(*fov, fmt::format("must be below 180 degrees (got {})", cam.fov_degrees));
    }
    if (const Param* sw = params.find("screenwindow")) {
        params.expect_type(*sw, {ParamType::Float});
        params.expect_count(*sw, 4);
        if (sw->numbers[0] >= sw->numbers[1] || sw->numbers[2] >= sw->numbers[3])
            params.fail(*sw, "needs xmin < xmax and ymin < ymax");
        cam.has_screen_window = true;
        for (int i = 0; i < 4; ++i)
            cam.screen_window[i] = float(sw->numbers[i]);
    }
    for (const char* name : {"lensradius", "focaldistance"}) {
        if (const Param* p = params.find(name)) {
            params.get_float(name, 0, Range::NonNegative);
            warn(p->loc, std::string("parameter \"") + p->decl() +
                             "\" of Camera is not honoured "
                             "(mltedit renders a pinhole)");
        }
    }
    report_unused(params);
}

void SceneParser::option_directive(const Token& word, Lexer& lexer) {
    const std::string& d = word.text;
    if (d == "Option") {
        ParamList params = ParamList::parse(lexer);
        for (const Param& p : params.all())
            warn(p.loc, "Option \"" + p.decl() + "\" is not honoured by mltedit");
        return;
    }
    if (d == "Attribute") {
        require_world(word);
        Token target = expect_string(lexer, word, "a target (shape, light, material, ...)");
        ParamList params = ParamList::parse(lexer);
        warn(word.loc, "Attribute \"" + target.text + "\" is ignored by mltedit");
        return;
    }
    require_options(word);
    Token type = expect_string(lexer, word, "a type name");
    ParamList params = ParamList::parse(lexer);
    params.set_context(d + " \"" + type.text + "\"");
    if (d == "Film") {
        if (type.text == "gbuffer" || type.text == "spectral")
            warn(type.loc, "Film \"" + type.text + "\" is rendered as an \"rgb\" film");
        else if (type.text != "rgb" && type.text != "image")
            throw SceneError(type.loc,
                             "film type \"" + type.text + "\" is not supported (expected \"rgb\")");
        scene_.width = params.get_int("xresolution", scene_.width, Range::Positive);
        scene_.height = params.get_int("yresolution", scene_.height, Range::Positive);
        scene_.film_filename = params.get_string("filename", scene_.film_filename);
    } else if (d == "Sampler") {
        scene_.spp = params.get_int("pixelsamples", scene_.spp, Range::Positive);
    } else if (d == "Integrator") {
        // Every integrator name is accepted (bdpt, volpath, sppm, mlt, ...): the image they
        // converge to is the same, and mltedit renders it with its own sampler. Only maxdepth
        // carries over; the note is one line, whatever other parameters the integrator has.
        scene_.integrator = type.text;
        bool has_depth = params.has("maxdepth");
        scene_.max_depth = params.get_int("maxdepth", scene_.max_depth, Range::NonNegative);
        if (type.text != "path") {
            bool others = false;
            for (const Param& p : params.all())
                others |= !p.used;
            params.mark_all_used();
            warn(type.loc,
                 "Integrator \"" + type.text +
                     "\" is not implemented: mltedit's own path sampler is used" +
                     (has_depth ? fmt::format(" (maxdepth {} is honoured", scene_.max_depth)
                                : std::string(" (maxdepth 5, pbrt's default")) +
                     (others ? "; its other parameters are ignored)" : ")"));
        }
    } else if (d == "PixelFilter") {
        if (type.text != "box") {
            params.mark_all_used();
            warn(type.loc, "PixelFilter \"" + type.text +
                               "\" is not honoured: mltedit uses a "
                               "box filter of radius 0.5");
        } else {
            float rx = params.get_float("xradius", 0.5f, Range::Positive);
            float ry = params.get_float("yradius", 0.5f, Range::Positive);
            if (rx != 0.5f || ry != 0.5f)
                warn(type.loc, "the box filter radius is not honoured: mltedit uses 0.5");
        }
    } else if (d == "Accelerator") {
        params.mark_all_used(); // mltedit builds its own BVH; the choice does not change images
    } else if (d == "ColorSpace") {
        if (type.text != "srgb")
            throw SceneError(type.loc, "ColorSpace \"" + type.text +
                                           "\" is not supported (mltedit renders in \"srgb\")");
    }
    report_unused(params);
}

} // namespace mltedit
