#include "displaynode/reproject/gl/gl_program.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <cstdio>
#include <stdexcept>
#include <vector>

namespace hrr::displaynode::gl {

namespace {

std::string log_of(GLuint object, bool program) {
    GLint length = 0;
    program ? glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length) : glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> text(std::size_t(std::max(length, 1)));
    program ? glGetProgramInfoLog(object, GLsizei(text.size()), nullptr, text.data())
            : glGetShaderInfoLog(object, GLsizei(text.size()), nullptr, text.data());
    return text.data();
}

GLuint compile(const std::string& what, GLenum kind, const std::string& text) {
    const GLuint shader = glCreateShader(kind);
    const char* source = text.c_str();
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
        const std::string log = log_of(shader, false);
        glDeleteShader(shader);
        throw std::runtime_error(what + (kind == GL_VERTEX_SHADER ? ": vertex" : ": fragment") + " shader does not compile: " + log);
    }
    return shader;
}

}  // namespace

GlProgram::GlProgram(const std::string& what, const std::string& vertex_source, const std::string& fragment_source) {
    const GLuint vertex = compile(what, GL_VERTEX_SHADER, vertex_source);
    GLuint fragment = 0;
    try {
        fragment = compile(what, GL_FRAGMENT_SHADER, fragment_source);
    } catch (...) {
        glDeleteShader(vertex);
        throw;
    }
    program_ = glCreateProgram();
    glAttachShader(program_, vertex);
    glAttachShader(program_, fragment);
    glLinkProgram(program_);
    glDeleteShader(vertex);
    glDeleteShader(fragment);
    GLint ok = GL_FALSE;
    glGetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
        const std::string log = log_of(program_, true);
        glDeleteProgram(program_);
        throw std::runtime_error(what + ": program does not link: " + log);
    }
}

GlProgram::~GlProgram() { glDeleteProgram(program_); }

int GlProgram::uniform(const char* name) const { return glGetUniformLocation(program_, name); }

void check_gl(const char* what) {
    if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
        while (glGetError() != GL_NO_ERROR) {
        }
        char code[16];
        std::snprintf(code, sizeof code, "0x%04x", unsigned(error));
        throw std::runtime_error(std::string("GL reprojection: ") + what + " failed (GL error " + code + ")");
    }
}

}  // namespace hrr::displaynode::gl
