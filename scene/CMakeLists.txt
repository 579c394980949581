# scene/: SB nodes, skeletons, rotation orders, skinning, muscles, model and motion I/O.
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(draco REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tinyxml2 REQUIRED)  # XMT-A (Debian libtinyxml2-dev)
file(GLOB SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bonestream_scene STATIC ${SCENE_SOURCES})
target_include_directories(bonestream_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bonestream_scene PUBLIC bonestream::codec glm::glm
                      PRIVATE TinyGLTF::TinyGLTF draco::draco ZLIB::ZLIB nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
add_library(bonestream::scene ALIAS bonestream_scene)
