molten_app(molten-mesh SOURCES main.cpp DEPS molten::mesh)
