# Mirror-twin maps of a tag layout (docs/trust.md): twin distance and separation time, beside the
# observability maps.
target_sources(relsafe_verify PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/twin_maps.cpp)
