//! With the feature `ros`: the ROS 1 message types generated from `ros/` (roslibrust's codegen)
//! into `OUT_DIR/ros_msgs.rs`, for `live::ros`.

fn main() {
    #[cfg(feature = "ros")]
    {
        println!("cargo:rerun-if-changed=ros");
        let dir = std::path::PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it")).join("ros");
        let (source, _) = roslibrust_codegen::find_and_generate_ros_messages_without_ros_package_path(vec![dir])
            .expect("the ROS message definitions in ros/");
        let out = std::path::PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join("ros_msgs.rs");
        std::fs::write(out, source.to_string()).expect("OUT_DIR is writable");
    }
}
