# Darknet YOLO (v3/v4/v4-tiny) on OpenCV DNN; give your .cfg/.weights/.names (docs/perception.md).
#   revolt-eval detector=yolo detector.cfg_path=yolov4-tiny.cfg detector.weights_path=yolov4-tiny.weights detector.names_path=coco.names
type: yolo
cfg_path: null              # Darknet network .cfg file
weights_path: null          # Darknet .weights file
names_path: null            # class names, one per line, in the network's order
category_map: null          # {network class name: our category}, beyond the built-in COCO aliases
categories: null            # vocabulary reported; null = the 21 ObjectNav categories
input_size: null            # [width, height] network input; null = the cfg's [net] size
letterbox: false            # letter-box (keep aspect) instead of a plain resize
conf_threshold: 0.25        # lowest confidence (objectness x class probability)
nms_threshold: 0.45         # NMS IoU threshold
class_agnostic_nms: false   # one NMS over all classes instead of one per class
depth_band_m: 0.3           # pixels within this of the box's median depth form the mask, metres
stride: 1                   # depth pixels used for positions, every stride-th
