# Wire types of the spacecraft bus. The generated C code (hil_msgs.h / hil_msgs.c) is linked
# only by bus/dds (PRIVATE); everything else uses the domain types in bus/dds/messages.hpp.
idlc_generate(TARGET hil_msgs_idl FILES hil_msgs.idl WARNINGS no-implicit-extensibility)
