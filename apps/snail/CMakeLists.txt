molten_app(molten-snail SOURCES main.cpp DEPS molten::mesh)
