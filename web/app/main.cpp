// heed-web: the dashboard, Foxglove and recording process (see heed/web/app.hpp).
#include "heed/web/app.hpp"

int main(int argc, char** argv) { return heed::web::web_main(argc, argv); }
