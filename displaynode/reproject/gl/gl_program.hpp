#pragma once
// A linked GLSL program from a vertex and a fragment shader's source; compile and link errors throw
// std::runtime_error with the driver's log, named by `what`. Needs a current context.

#include <string>

namespace hrr::displaynode::gl {

class GlProgram {
public:
    GlProgram(const std::string& what, const std::string& vertex_source, const std::string& fragment_source);
    ~GlProgram();
    GlProgram(const GlProgram&) = delete;
    GlProgram& operator=(const GlProgram&) = delete;

    unsigned id() const { return program_; }
    int uniform(const char* name) const;  // -1 where the program has none of that name (the driver left it out)

private:
    unsigned program_ = 0;
};

// Throws std::runtime_error with GL's error where a call before it failed (out of memory, a size beyond a
// limit), naming `what`; the error flags cleared.
void check_gl(const char* what);

}  // namespace hrr::displaynode::gl
