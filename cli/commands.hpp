// Subcommands of `heed` implemented in cli/ by the transport's owner.
#pragma once

// heed topic list | echo NAME | hz NAME: look at a running system over DDS
// (cli/topic.cpp). argv[0] is "topic".
int topic_main(int argc, char** argv);
