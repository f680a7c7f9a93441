// The viewer's display loop, after the thesis's system (section 4.1): the scene stays resident on
// the backend, each frame sends only the camera, lights and settings, and the image reaches the
// screen through an OpenGL pixel buffer object: with the CUDA backend the buffer is mapped into
// CUDA and the backend writes the display pixels into it on the device (gl_cuda_interop.h), else
// the host image is uploaded into it. A render thread owns the ViewSession, so the window stays
// responsive while a slow frame renders, and renders only when something changed (RedrawSignal);
// the panel (Dear ImGui) edits the settings.
#define GL_GLEXT_PROTOTYPES 1
#include "view_window.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <GLFW/glfw3.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>

#include "backends/imgui_impl_glfw.h"
#include "backends/imgui_impl_opengl2.h"
#include "imgui.h"
#include "octrace/error.h"
#include "octrace/image_io.h"
#include "octrace/octree_layout.h"
#include "octrace/registry.h"
#include "orbit_camera.h"
#include "render_thread.h"
#if OCTRACE_HAVE_CUDA_GL_INTEROP
#include "gl_cuda_interop.h"
#endif

namespace octrace::view {

namespace {

std::string glfw_error() {
  const char* text = nullptr;
  glfwGetError(&text);
  return text ? text : "unknown GLFW error";
}

// A combo box over `names`; returns true when the user picked a different one.
bool combo(const char* label, std::string& value, const std::vector<std::string>& names) {
  bool changed = false;
  if (ImGui::BeginCombo(label, value.c_str())) {
    for (const std::string& n : names)
      if (ImGui::Selectable(n.c_str(), n == value) && n != value) {
        value = n;
        changed = true;
      }
    ImGui::EndCombo();
  }
  return changed;
}

const char* const kEffects[4] = {"shadows", "reflection", "refraction", "specular"};

// The scene's primitive kinds plus the effects ticked in the panel, as a --features list.
std::string features_text(const std::vector<std::string>& scene_features,
                          const std::array<bool, 4>& effects) {
  std::string text;
  for (const std::string& n : scene_features)
    if (n == "triangles" || n == "spheres") text += (text.empty() ? "" : ",") + n;
  for (int i = 0; i < 4; ++i)
    if (effects[i]) text += std::string(text.empty() ? "" : ",") + kEffects[i];
  return text;
}

// The panel: settings (edits q, returns true when they changed), lights, and the last frame's
// numbers.
bool draw_panel(Request& q, std::array<bool, 4>& effects,
                const std::vector<std::string>& scene_features, const Result& r) {
  bool changed = false;
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::Begin("octrace", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  std::vector<std::string> backends, layouts, traversals;
  for (const auto& s : backend_statuses())
    if (s.usable) backends.push_back(s.name);
  for (Layout l : all_layouts()) layouts.emplace_back(layout_name(l));
  for (Traversal t : all_traversals()) traversals.emplace_back(traversal_name(t));
  changed |= combo("backend", q.so.backend, backends);
  changed |= combo("layout", q.so.layout, layouts);
  changed |= combo("traversal", q.so.traversal, traversals);
  ImGui::Text("effects");
  bool effects_changed = false;
  for (int i = 0; i < 4; ++i) {
    if (i) ImGui::SameLine();
    effects_changed |= ImGui::Checkbox(kEffects[i], &effects[i]);
  }
  if (effects_changed) {
    q.so.features = features_text(scene_features, effects);
    changed = true;
  }
  changed |= combo("triangle", q.so.triangle, {"watertight", "mt"});
  changed |= combo("sphere", q.so.sphere, {"robust", "quadratic"});
  changed |= combo("box", q.so.box, {"robust", "plain"});
  changed |= combo("offset", q.vo.offset, {"error-bound", "epsilon", "none"});
  int spp = static_cast<int>(q.vo.spp), bounces = static_cast<int>(q.vo.max_bounces);
  if (ImGui::SliderInt("spp", &spp, 1, 64)) {
    q.vo.spp = static_cast<unsigned>(spp);
    changed = true;
  }
  if (ImGui::SliderInt("max bounces", &bounces, 0, OCT_MAX_BOUNCES_LIMIT)) {
    q.vo.max_bounces = static_cast<unsigned>(bounces);
    changed = true;
  }
  for (std::size_t i = 0; i < q.lights.size(); ++i)
    ImGui::DragFloat3(fmt::format("light {}", i).c_str(), q.lights[i].position.data(), 0.01f);
  ImGui::Separator();
  ImGui::Text("%s: %s", r.backend.c_str(), r.device.c_str());
  ImGui::Text("variant %s", r.variant.c_str());
  ImGui::TextWrapped("display: %s", r.display.describe().c_str());
  ImGui::Text("%ux%u  frame %.2f ms  %.2f Mrays/s", r.width, r.height, r.report.frame_ms,
              r.report.mrays);
  ImGui::Text("rays: primary %llu  shadow %llu  reflection %llu  refraction %llu",
              static_cast<unsigned long long>(r.report.rays.primary),
              static_cast<unsigned long long>(r.report.rays.shadow),
              static_cast<unsigned long long>(r.report.rays.reflection),
              static_cast<unsigned long long>(r.report.rays.refraction));
  ImGui::Text("octree: %llu nodes, %.2f MiB, built in %.1f ms",
              static_cast<unsigned long long>(r.octree_nodes),
              static_cast<double>(r.octree_bytes) / (1024.0 * 1024.0), r.build_ms);
  if (!r.error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", r.error.c_str());
  ImGui::TextDisabled("drag: orbit  right drag: pan  wheel: zoom  P: print camera");
  ImGui::End();
  return changed;
}

// The GL objects that show a frame: a pixel buffer object the frame is written into (mapped into
// CUDA on the interop path, mapped by OpenGL for the host upload) and a texture it is unpacked to,
// drawn as one quad over the window.
struct Screen {
  GLuint pbo = 0, tex = 0;
  std::uint32_t width = 0, height = 0;  // of the texture
  std::size_t pbo_bytes = 0;
  Screen() {
    glGenBuffers(1, &pbo);
    glGenTextures(1, &tex);
  }
  // Gives the buffer storage of `bytes`; true when it was (re)specified, which drops any CUDA
  // registration's meaning, so the caller registers again.
  bool size_pbo(std::size_t bytes) {
    if (bytes == pbo_bytes) return false;
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, pbo);
    glBufferData(GL_PIXEL_UNPACK_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr, GL_STREAM_DRAW);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    pbo_bytes = bytes;
    return true;
  }
  // The host path: the frame's RGBA bytes copied into the buffer, then unpacked.
  void upload(const Result& r) {
    size_pbo(r.rgba.size());
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, pbo);
    if (void* dst = glMapBuffer(GL_PIXEL_UNPACK_BUFFER, GL_WRITE_ONLY)) {
      std::copy(r.rgba.begin(), r.rgba.end(), static_cast<std::uint8_t*>(dst));
      glUnmapBuffer(GL_PIXEL_UNPACK_BUFFER);
    }
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    unpack(r.width, r.height);
  }
  // The buffer's first width x height RGBA pixels into the texture (glTexSubImage2D from the
  // bound pixel buffer: the bytes stay on the GPU).
  void unpack(std::uint32_t w, std::uint32_t h) {
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, pbo);
    glBindTexture(GL_TEXTURE_2D, tex);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (w != width || h != height)
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, static_cast<GLsizei>(w), static_cast<GLsizei>(h), 0,
                   GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, static_cast<GLsizei>(w), static_cast<GLsizei>(h),
                    GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    width = w;
    height = h;
  }
  // The texture read back: the bytes the screen shows, to check the PBO path delivered the frame.
  std::vector<std::uint8_t> read_back() const {
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(width) * height * 4);
    glBindTexture(GL_TEXTURE_2D, tex);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
    return bytes;
  }
  void draw() const {
    if (!width) return;
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, tex);
    glBegin(GL_QUADS);  // the frame's first row is its top
    glTexCoord2f(0, 1);
    glVertex2f(-1, -1);
    glTexCoord2f(1, 1);
    glVertex2f(1, -1);
    glTexCoord2f(1, 0);
    glVertex2f(1, 1);
    glTexCoord2f(0, 0);
    glVertex2f(-1, 1);
    glEnd();
    glDisable(GL_TEXTURE_2D);
  }
  ~Screen() {
    glDeleteBuffers(1, &pbo);
    glDeleteTextures(1, &tex);
  }
};

// Mouse motion to camera motion; true when the camera moved.
bool handle_mouse(GLFWwindow* win, Camera& cam, double& last_x, double& last_y, float scroll) {
  double x, y;
  glfwGetCursorPos(win, &x, &y);
  const float dx = static_cast<float>(x - last_x), dy = static_cast<float>(y - last_y);
  last_x = x;
  last_y = y;
  int w, h;
  glfwGetWindowSize(win, &w, &h);
  const float scale = 1.0f / static_cast<float>(std::max(h, 1));
  bool moved = false;
  if (!ImGui::GetIO().WantCaptureMouse) {
    if (glfwGetMouseButton(win, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS && (dx || dy)) {
      cam = orbit(cam, -3.0f * dx * scale, -3.0f * dy * scale);
      moved = true;
    }
    if (glfwGetMouseButton(win, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS && (dx || dy)) {
      cam = pan(cam, -dx * scale, dy * scale);
      moved = true;
    }
    if (scroll != 0.0f) {
      cam = zoom(cam, scroll);
      moved = true;
    }
  }
  return moved;
}

// The window's back buffer as just drawn (the frame and the panel), rows top first.
void capture(int w, int h, ShownFrame& f) {
  const std::size_t row = static_cast<std::size_t>(w) * 3;
  std::vector<std::uint8_t> bottom_up(row * static_cast<std::size_t>(h));
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
  f.window_rgb.resize(bottom_up.size());
  for (int y = 0; y < h; ++y)
    std::copy_n(bottom_up.data() + row * static_cast<std::size_t>(h - 1 - y), row,
                f.window_rgb.data() + row * static_cast<std::size_t>(y));
  f.window_width = static_cast<std::uint32_t>(w);
  f.window_height = static_cast<std::uint32_t>(h);
}

#if OCTRACE_HAVE_CUDA_GL_INTEROP
// The interop handshake's window side: when the render thread waits for a mapped buffer, size the
// pixel buffer (unregistered from CUDA first: re-specifying it would leave the registration
// stale), register it, map it and hand the pointer over; on any failure say why, and the render
// thread stays on the host upload.
void offer_mapped_buffer(RenderThread& worker, Screen& screen, CudaGlBuffer& interop) {
  const std::size_t want = worker.wanted_target();
  if (!want) return;
  if (want != screen.pbo_bytes) {
    interop.detach();
    screen.size_pbo(want);
  }
  std::string why;
  if (!interop.attached()) why = interop.attach(screen.pbo);
  void* ptr = nullptr;
  std::size_t got = 0;
  if (why.empty()) try {
      ptr = interop.map(got);
    } catch (const std::exception& e) {
      why = e.what();
    }
  if (ptr) {
    worker.give_target(ptr, got);
  } else {
    interop.detach();
    worker.refuse_target(why);
  }
}
#endif

float g_scroll = 0.0f;  // wheel steps since the last frame (GLFW's callback has no user slot free
                        // once ImGui chains it)

}  // namespace

ShownFrame run_view_window(ViewSession& session, const WindowOptions& o) {
  glfwSetErrorCallback(nullptr);
  if (!glfwInit())
    throw Error(
        fmt::format("view: no display ({}); set DISPLAY or run under xvfb-run", glfw_error()));
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 1);
  GLFWwindow* win = glfwCreateWindow(static_cast<int>(o.width), static_cast<int>(o.height),
                                     "octrace view", nullptr, nullptr);
  if (!win) {
    const std::string why = glfw_error();
    glfwTerminate();
    throw Error(fmt::format("view: cannot open a window ({})", why));
  }
  glfwMakeContextCurrent(win);
  glfwSwapInterval(1);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the working directory
  ImGui_ImplGlfw_InitForOpenGL(win, true);
  ImGui_ImplOpenGL2_Init();
  glfwSetScrollCallback(win, [](GLFWwindow* w, double xo, double yo) {
    ImGui_ImplGlfw_ScrollCallback(w, xo, yo);
    g_scroll += static_cast<float>(yo);
  });

  Request q;
  q.camera = session.camera;
  q.lights = session.lights;
  q.so = session.scene_options();
  q.vo = session.view_options();
  int fb_w, fb_h;
  glfwGetFramebufferSize(win, &fb_w, &fb_h);
  q.width = static_cast<std::uint32_t>(std::max(fb_w, 1));
  q.height = static_cast<std::uint32_t>(std::max(fb_h, 1));
  // The effects ticked at the start: what the scene calls for (the kernel's default mask).
  const std::vector<std::string> scene_features = session.scene().features();
  std::array<bool, 4> effects{};
  for (int i = 0; i < 4; ++i)
    for (const std::string& n : scene_features) effects[i] = effects[i] || n == kEffects[i];
  Result shown;
  int displayed = 0;
  ShownFrame f;
  {
    Screen screen;
#if OCTRACE_HAVE_CUDA_GL_INTEROP
    CudaGlBuffer interop;  // destroyed after the worker stops, before the buffer is deleted
#endif
    // --frames counts rendered frames, so the headless runs render continuously; otherwise only a
    // change renders, and the window sleeps in glfwWaitEventsTimeout until an event or a frame.
    const bool continuous = o.frames > 0;
    RenderThread worker(session, q, continuous);
    std::string path_said;
    double mx, my;
    glfwGetCursorPos(win, &mx, &my);
    bool p_down = false;
    const auto started = std::chrono::steady_clock::now();
    while (!glfwWindowShouldClose(win)) {
      // ImGui lays the panel out over its first frames, so those do not wait for events.
      glfwWaitEventsTimeout(continuous || ImGui::GetFrameCount() < 4 ? 0.005 : 0.5);
      ImGui_ImplOpenGL2_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      bool changed = handle_mouse(win, q.camera, mx, my, g_scroll);
      g_scroll = 0.0f;
      glfwGetFramebufferSize(win, &fb_w, &fb_h);
      if (fb_w > 0 && fb_h > 0 &&
          (static_cast<std::uint32_t>(fb_w) != q.width ||
           static_cast<std::uint32_t>(fb_h) != q.height)) {
        q.width = static_cast<std::uint32_t>(fb_w);
        q.height = static_cast<std::uint32_t>(fb_h);
        changed = true;
      }
      const bool p_now = glfwGetKey(win, GLFW_KEY_P) == GLFW_PRESS;
      if (p_now && !p_down && !ImGui::GetIO().WantCaptureKeyboard) {
        std::printf("%s\n", camera_cli_options(q.camera).c_str());
        std::fflush(stdout);
      }
      p_down = p_now;
      const std::vector<api::Light> lights_before = q.lights;
      changed |= draw_panel(q, effects, scene_features, shown);
      for (std::size_t i = 0; i < q.lights.size(); ++i)
        changed |= q.lights[i].position != lights_before[i].position;
      if (changed) worker.submit(q);
      if (worker.fetch(shown)) {
        if (!shown.error.empty()) {  // keep the panel on the settings in force
          q.so = shown.so;
          q.vo = shown.vo;
        }
        const std::string path = shown.display.describe();
        if (path != path_said) {
          std::printf("view: display path: %s\n", path.c_str());
          std::fflush(stdout);
          path_said = path;
        }
#if OCTRACE_HAVE_CUDA_GL_INTEROP
        // A frame finished after a mapping is the frame that used it (the render thread asks for
        // the next one only after storing this one), so OpenGL may have the buffer back.
        interop.unmap();
        if (!shown.in_pbo && interop.attached()) interop.detach();
#endif
        if (shown.in_pbo) {
          screen.unpack(shown.width, shown.height);
          ++displayed;
        } else if (!shown.pixels.empty()) {
          screen.upload(shown);
          ++displayed;
        }
      }
#if OCTRACE_HAVE_CUDA_GL_INTEROP
      // After the fetch above, so a buffer is mapped again only once the frame in it was unpacked.
      if (!interop.mapped()) offer_mapped_buffer(worker, screen, interop);
#endif
      ImGui::Render();
      glViewport(0, 0, fb_w, fb_h);
      glClearColor(0, 0, 0, 1);
      glClear(GL_COLOR_BUFFER_BIT);
      screen.draw();
      ImGui_ImplOpenGL2_RenderDrawData(ImGui::GetDrawData());
      // ImGui lays an auto-sized panel out in its first frames before drawing it.
      const bool last = o.frames > 0 && displayed >= o.frames && ImGui::GetFrameCount() > 3;
      if (last && o.capture_window) capture(fb_w, fb_h, f);
      glfwSwapBuffers(win);
      if (last) {
        const std::vector<std::uint8_t> on_screen = screen.read_back();
        if (shown.in_pbo) {  // the frame exists only on the GPU: the screenshot reads it back
          f.frame_rgb.resize(on_screen.size() / 4 * 3);
          for (std::size_t i = 0; i < on_screen.size() / 4; ++i) {
            if (on_screen[4 * i + 3] != 255)
              throw Error("view: the interop frame's alpha is not opaque at pixel " +
                          std::to_string(i));
            std::copy_n(on_screen.data() + 4 * i, 3, f.frame_rgb.data() + 3 * i);
          }
        } else if (on_screen != shown.rgba) {
          throw Error("view: the texture on the screen differs from the rendered frame");
        }
        break;
      }
      if (o.seconds > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() >=
              o.seconds)
        break;
    }
  }
  ImGui_ImplOpenGL2_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(win);
  glfwTerminate();
  std::printf(
      "view: %d frames displayed, the last %ux%u in %.2f ms on %s, display path %s\n", displayed,
      shown.width, shown.height, shown.report.frame_ms, shown.backend.c_str(),
      shown.display.path == DisplayPath::cuda_gl_interop ? "cuda-gl interop" : "host upload");
  f.pixels = std::move(shown.pixels);
  f.width = shown.width;
  f.height = shown.height;
  f.displayed = displayed;
  f.display = shown.display;
  return f;
}

}  // namespace octrace::view
