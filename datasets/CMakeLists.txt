# icv-make-demo: renders the demo data set (a green tea box on a table, with exact masks), so the
# demo needs no external data. Run: build/bin/icv-make-demo --out build/demo-data [--seed N]
add_executable(icv-make-demo generate_demo.cpp)
target_link_libraries(icv-make-demo PRIVATE cgpip CLI11::CLI11 nlohmann_json::nlohmann_json)
