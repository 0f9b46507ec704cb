# The targets seen at one time (header.stamp); each is tracked as an AIS report would be.
std_msgs/Header header
dgpmp2_msgs/Target[] targets
