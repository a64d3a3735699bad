%YAML:1.0
---
forest:
   format: 3
   is_classifier: 1
   var_all: 3
   var_count: 2
   ord_var_count: 2
   cat_var_count: 1
   training_params:
      use_surrogates: 0
      max_categories: 10
      regression_accuracy: 0.
      max_depth: 3
      min_sample_count: 2
      cross_validation_folds: 0
      nactive_vars: 0
   global_var_idx: 1
   var_idx: [ 0, 1 ]
   var_type: [ 0, 0, 1 ]
   cat_ofs: [ 0, 0, 0, 0 ]
   class_labels: [ 0, 1, 2 ]
   missing_subst: [ 0., 0., 0. ]
   oob_error: 0.
   ntrees: 3
   trees:
      -
         nodes:
            -
               depth: 0
               value: 2.
               norm_class_idx: 2
               splits:
                  - { var:0, quality:3.7413917541503906e+01,
                      le:-6.4397789537906647e-02 }
            -
               depth: 1
               value: 2.
               norm_class_idx: 2
               splits:
                  - { var:1, quality:3.7117645263671875e+01,
                      le:1.5910965204238892e-01 }
            -
               depth: 2
               value: 0.
               norm_class_idx: 0
               splits:
                  - { var:1, quality:1.5500000000000000e+01,
                      le:-2.4722269177436829e-01 }
            -
               depth: 3
               value: 0.
               norm_class_idx: 0
            -
               depth: 3
               value: 0.
               norm_class_idx: 0
            -
               depth: 2
               value: 2.
               norm_class_idx: 2
            -
               depth: 1
               value: 1.
               norm_class_idx: 1
               split          value: 2.
               norm_class_idx: 2
            -
               depth: 2
               value: 1.
               norm_class_idx: 1
      -
         nodes:
            -
               depth: 0
               value: 1.
               norm_class_idx: 1
               : 2
   cat_var_count: 1
   training_params:
      use_surrogates: 0
      max_categories: 10
      regression_accuracy: 0.
      max_depth: 3
      min_sample_count: 2
      cross_validation_folds: 0
      nactive_vars: 0
   global_var_idx: 1
   var_idx: [ 0, 1 ]
   var_type: [ 0, 0, 1 ]
   cat_ofs: [ 0, 0, 0, 0 ]
   class_labels: [ 0, 1, 2 ]
   missing_subst: [ 0., 0., 0. ]
   oob_error: 0.
   ntrees: 3
   trees:
      -
         nodes:
            -
               depth: 0
               value: 2.
               norm_class_idx: 2
               splits:
                  - { var:0, quality:3.7413917541503906e+01,
                      le:-6.4397789537906647e-02 }
            -
               depth: 1
               value: 2.
               norm_class_idx: 2
               splits:
                  - { var:1, quality:3.7117645263671875e+01,
                      le:1.5910965204238892e-01 }
            -
               depth: 2
               value: 0.
               norm_class_idx: 0
               splits:
                  - { var:1, quality:1.5500000000000000e+01,
                      le:-2.4722269177436829e-01 }
            -
               depth: 3
               value: 0.
               norm_class_idx: 0
            -
               depth: 3
               value: 0.
               norm_class_idx: 0
            -
               depth: 2
               value: 2.
               norm_class_idx: 2
            -
               depth: 1
               value: 1.
               norm_class_idx: 1
               split          value: 2.
               norm_class_idx: 2
            -
               depth: 2
               value: 1.
               norm_class_idx: 1
      -
         nodes:
            -
               depth: 0
               value: 1.
               norm_class_idx: 1
               splits:
                  - { var:1, quality:3.9209300994873047e+01,
                      le:8.3852231502532959e-02 }
            -
               depth: 1
               value: 1.
               norm_class_idx: 1
               splits:
                  - { var:1, quality:2.5820175170898438e+01,
                      le:-2.9944804310798645e-01 }
            -
               depth: 2
               value: 0.
               norm_class_idx: 0
               splits:
                  - { var:1, quality:1.5444444656372070e+01,
                      le:-3.6194640398025513e-01 }
            -
               depth: 3
               value: 1.
               norm_class_idx: 1
            -
               depth: 3
               value: 0.
               norm_class_idx: 0
            -
               depth: 2               value: 1.
               norm_class_idx: 1
               splits:
                  - { var:0, quality:1.7666666030883789e+01,
                      le:-6.6058084368705750e-02 }
            -
               depth: 3
               value: 0.
               norm_class_idx: 0
            -
               depth: 3
               value: 1.
               norm_class_idx: 1
            -
               depth: 1
               value: 2.
               norm_class_idx: 2
      -
         nodes:
            -
               depth: 0
               value: 1.
 ass_idx: 1
            -
               depth: 3
               value: 0.
               norm_class_idx: 0
            -
               depth: 2
               value: 1.
               norm_class_idx: 1
